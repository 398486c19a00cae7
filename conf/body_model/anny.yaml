# Anny (Apache-2.0, data in the wheel): the free default body model for SMPL-parameter sources.
name: anny
model_dir: null
