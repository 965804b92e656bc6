# Published snapfit datasets, resolved by `snapfit download name=NAME` and
# snapfit.loaders.open("NAME"). Entry format:
#
#   NAME:
#     version: "1"
#     format: snapfit/1
#     urls: [https://host/NAME-v1.tar.gz, https://mirror/NAME-v1.tar.gz]   # tried in order
#     sha256: <64 hex digits of the archive file>
#     size: <bytes of the archive file>
#     archive: tar.gz            # or zip
#     description: what it holds, how it was made
#     license: CC-BY-4.0
#
# snapfit.dataset.publish.publish(dataset, out_dir, name) packs a dataset into a
# reproducible archive and returns this entry for it.
#
# Honest status: nothing is published yet. The paper's authors (Kumar et al.,
# arXiv 2511.18153) have not released their ~500-trial FR3 recordings, and no
# snapfit release archive has been uploaded anywhere. An entry goes here only
# with a real URL and the checksum of the uploaded file; until then use a
# registry of your own: `snapfit download name=NAME registry=my_registry.yaml`.
datasets: {}
