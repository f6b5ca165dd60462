"""Reinforcement learning on pbrlang tasks: Gymnasium adapter, programs as policies, DRL baselines."""
