# Retargeting (PhySINK and baselines): pipeline.retarget.run.RetargetConfig.
method: physink            # the method whose output is the retargeted dataset
evaluate: [ik, sink, sink_feasibility, sink_feasibility_ground, physink]   # quality measured for each
max_eval_chunks: 24        # evaluate the other methods on N chunks of each source, spread over its shards (null: all)
ground_band: 0.025         # re-grounding of the shape-adapted human (m)
stance_blend_s: null       # s: the targets' feet in contact put at the human's sole heights, blended
                           # over this long on each side (pipeline/retarget/stance.py; null: off)

fidelity:                  # shared by sink, sink_* and physink (pipeline.retarget.physink.Weights)
  keypoint: 1.0            # global match, L1 (m)
  posture: 0.02            # pull of every solved joint to the default pose (rad; beyond the paper:
                           # steadies joints the keypoints hardly see, such as a shoulder yaw)
  bone_vector: 1.0         # local match, position (m)
  bone_direction: 0.3      # local match, direction
  smooth_root: 1.0         # second differences of the root position (m)
  smooth_rotation: 0.1     # ... of the root rotation (rad)
  smooth_joint: 0.02       # ... of the joint angles (rad)

methods:                   # physics terms added to the fidelity terms
  sink: {}
  sink_feasibility: {limits: true, feasibility_velocity: 1000.0}
  sink_feasibility_ground: {limits: true, feasibility_velocity: 1000.0, ground: 100.0}
  physink: {limits: true, twist: true, feasibility_velocity: 1000.0, ground: 100.0, skate: 2000.0, penetration: 100.0}

solver:                    # Levenberg-Marquardt (pipeline.retarget.physink.SolverSettings)
  max_iterations: 8
  frame_iterations: 2
  tolerance: 3.0e-3         # stop when an accepted step lowers the cost by less than this (relative)
  predict_ratio: 0.97      # banded: ... or when the next is predicted to, from two whole first-try steps, the last of gain ratio within 1 +- (1 - this) (null: off)
  damping: 1.0e-3
  irls_epsilon_m: 0.01
  skate_epsilon_m: 0.002
  max_retries: 8           # damping increases (x10 each) before giving up on a step
  backtracks: 1            # halvings of a rejected step tried before the damping grows
  max_step: 1.0            # trust region: no variable moves more than this per step (m, rad)
  hinge_margin: 0.1        # speed hinges gain curvature from 90% of their limit
  hinge_margin_m: 0.005    # the penetration hinge from 5 mm above the ground
  ground_touch_m: 0.0175   # grounding also where the target sole is this near the floor (null: planted frames only)
  contact_rounds: 2        # contact continuation: rounds that raise the ground weight of lifted contacts (0: off)
  contact_iterations: 2    # banded iterations per round
  contact_slack_m: 0.0075  # a labelled contact's sole point higher than this is lifted (m)
  contact_boost: 30.0      # factor on a lifted contact's ground weight per round
  pin_bounds: null         # a step that crosses a joint bound is moved to the minimiser with those joints
                           # fixed there instead of clipped: better steps, dearer ones (README);
                           # null: each robot's own pin_bounds (conf/robot/*.yaml; the H1-2 pins)

ik:                        # mink baseline (pipeline.retarget.ik.IkSettings)
  posture_cost: 0.01
  iterations: 4
  dt: 0.1
  damping: 1.0e-3
  solver: daqp
