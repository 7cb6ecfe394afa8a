# HS-RRT (Chang et al. 2019): weighted RRT whose tree is seeded with every state of the
# demonstration, replayed on the instance it was recorded on. It runs only there:
#   python -m carrt.run planner=hs_rrt instance='${demo.instance}'
_target_: carrt.planners.RRT
name: hs_rrt
prior:
  _target_: carrt.planners.FixedPrior
  weights: ${hand_weights}
seeder:
  _target_: carrt.planners.DemonstrationSeeder
  demo: ${demo}
