"""The DRL baseline's encoder for grid states (paper Appendix E): two convolutions of 32
filters (kernels 2 and 4) and a 512-unit linear layer, before actor and critic MLPs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

FEATURES = 512
HEADS = {"pi": [64, 64], "vf": [64, 64]}
"""The actor's and the critic's MLP (``net_arch`` in Stable-Baselines3)."""


class GridCNN(BaseFeaturesExtractor):
    """Reads a ``C x H x W`` grid state (:class:`ChannelsFirst`) into 512 features."""

    def __init__(self, observation_space: gym.spaces.Box, features_dim: int = FEATURES):
        super().__init__(observation_space, features_dim)
        channels = observation_space.shape[0]
        self.conv = nn.Sequential(
            nn.Conv2d(channels, 32, kernel_size=2), nn.ReLU(),
            nn.Conv2d(32, 32, kernel_size=4), nn.ReLU(),
            nn.Flatten(),
        )
        with torch.no_grad():
            n = self.conv(torch.zeros(1, *observation_space.shape)).shape[1]
        self.linear = nn.Sequential(nn.Linear(n, features_dim), nn.ReLU())

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return self.linear(self.conv(observations))


class ChannelsFirst(gym.ObservationWrapper):
    """An ``H x W x C`` uint8 state as ``C x H x W`` float32, the layout convolutions read
    (float, so that Stable-Baselines3 takes it as plain numbers, not as an image to rescale)."""

    MIN_SIDE = 5
    """The smallest grid side the two convolutions fit (2 + 4 - 1 cells)."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        space = env.observation_space
        h, w, c = space.shape
        if min(h, w) < self.MIN_SIDE:
            raise ValueError(f"a {h}x{w} grid is too small for the CNN (at least {self.MIN_SIDE}x{self.MIN_SIDE})")
        self.observation_space = gym.spaces.Box(0, float(space.high.max()), (c, h, w), np.float32)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(observation.transpose(2, 0, 1), dtype=np.float32)
