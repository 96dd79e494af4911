"""User-Centered Q-Learning for a robot exhibitor: the robot-side stack (no simulator imports).

camera -> ucql.perception (tracker) -> ucql.estimator -> ucql.states -> ucql.agent -> ucql.actions
-> robot. See docs/architecture.md.
"""

__version__ = "0.1.0"
