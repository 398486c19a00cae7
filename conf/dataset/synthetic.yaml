# @package _global_
# The embedded default: procedural motions with ground truth; needs no data on disk.
defaults:
  - /synthetic@sources.synthetic.generator: default
dataset: synthetic
test_sources: []   # sources that are tracking test sets of their own, never trained on
sources:
  synthetic:
    catalog: synthetic
    path: ${catalog.datasets.synthetic.path}
    read: ${catalog.datasets.synthetic.read}
