"""Goal navigation for mode 5: planner + any-angle shortening + follower, driven per tick."""

from robot_core.navigation.navigator import Navigator, NavOutput, NavState

__all__ = ["NavOutput", "NavState", "Navigator"]
