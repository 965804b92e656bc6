defaults:
  - _base
  - _self_

name: null               # registry name; null lists the registry
registry: null           # extra registry YAML (format of snapfit/data/datasets.yaml); null: $SNAPFIT_REGISTRY
cache_dir: null          # null: $SNAPFIT_CACHE, else $SNAPFIT_DATA, else ~/.cache/snapfit
force: false             # re-download even if a verified copy is cached
retries: 3               # attempts per mirror URL (pooch retries from the start; no resume)
timeout_s: 30.0          # socket timeout per request
progress: null           # pooch's progress bar; null: shown when stderr is a terminal
