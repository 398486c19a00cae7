# @package _global_
# The real sample motions in ${catalog.roots.shared}/motions (default ../shared/motions).
# Switch with: dvc exp run -S dataset=shared   (or python -m stages.<name> dataset=shared ...)
dataset: shared
# Sources that are tracking test sets of their own, never trained on (the video-derived PHUMA clip:
# the paper's unseen-video role). The motion library declares this key and records it.
test_sources: [phuma_smplx]
sources:
  cmu_bvh:
    catalog: cmu_bvh
    path: ${catalog.datasets.cmu_bvh.path}
    read: ${catalog.datasets.cmu_bvh.read}
  cmu_asfamc:
    catalog: cmu_asfamc
    path: ${catalog.datasets.cmu_asfamc.path}
    read: ${catalog.datasets.cmu_asfamc.read}
  phuma_smplx:
    catalog: phuma_smplx
    path: ${catalog.datasets.phuma_smplx.path}
    read: ${catalog.datasets.phuma_smplx.read}
  humanml3d:
    catalog: humanml3d
    path: ${catalog.datasets.humanml3d.path}
    read: ${catalog.datasets.humanml3d.read}
  holosoma_climb:
    catalog: holosoma_climb
    path: ${catalog.datasets.holosoma_climb.path}
    read: ${catalog.datasets.holosoma_climb.read}
    curation: ${catalog.datasets.holosoma_climb.curation}   # merged over conf/curation for this source
