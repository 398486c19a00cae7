# SMPL-X through the smplx package: needs the licensed model files (SMPLX_<GENDER>.npz).
name: smplx
model_dir: ${oc.env:SMPLX_MODEL_DIR,models/smplx}
