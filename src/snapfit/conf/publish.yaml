defaults:
  - _base
  - _self_

dataset: ???             # the dataset directory to pack (validated first)
out: ???                 # directory for <name>-v<version>.tar.gz
name: ???                # registry name
version: "1"             # archive version, part of the file name
url_base: null           # where the archive will be served (https); null: the entry's url is the
                         # bare file name, to be replaced after upload
description: ""
license: CC-BY-4.0
