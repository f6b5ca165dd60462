"""MiniGrid tasks on the Farama ``minigrid`` package (paper §5.2)."""
