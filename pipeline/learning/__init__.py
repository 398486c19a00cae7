"""Policy learning and evaluation in MuJoCo: motion library, tracking MDP, PPO, distillation."""
