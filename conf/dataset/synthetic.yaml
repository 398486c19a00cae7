# @package _global_
# The embedded default: procedural motions with ground truth; needs no data on disk.
defaults:
  - /synthetic@sources.synthetic.generator: default
dataset: synthetic
sources:
  synthetic:
    catalog: synthetic
    path: ${catalog.datasets.synthetic.path}
    read: ${catalog.datasets.synthetic.read}
