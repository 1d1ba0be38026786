"""Studies run on the sweep engine (``varistiff.sweep``): the Monte-Carlo robustness study of
a joint and of a robot, and the collision study."""
