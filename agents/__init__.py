"""Reinforcement-learning agents (Stable-Baselines3) for the parafoil environments."""
