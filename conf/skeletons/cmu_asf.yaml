# CMU Acclaim ASF/AMC skeletons. A joint is the start of the named bone ("root" is the pelvis).
# Units come from the ASF ':units length' line, so no scale is given here.
name: cmu_asf
format: asf_amc
units_to_metres: 1.0
up_axis: y
sole: {ankle_height: 0.09}
joints:
  pelvis: root
  left_hip: lfemur
  right_hip: rfemur
  spine1: upperback
  left_knee: ltibia
  right_knee: rtibia
  spine2: thorax
  left_ankle: lfoot
  right_ankle: rfoot
  spine3: {thorax: 0.5, lowerneck: 0.5}
  left_foot: ltoes
  right_foot: rtoes
  neck: upperneck
  left_collar: {lclavicle: 0.5, lhumerus: 0.5}
  right_collar: {rclavicle: 0.5, rhumerus: 0.5}
  head: head
  left_shoulder: lhumerus
  right_shoulder: rhumerus
  left_elbow: lradius
  right_elbow: rradius
  left_wrist: lwrist
  right_wrist: rwrist
