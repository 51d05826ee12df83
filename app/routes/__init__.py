"""Routes on the floor map to a browsed item, and step-by-step guidance along them.

Pure logic: this package imports no speech, UI or hardware module.
"""

from app.routes.floormap import FloorMap
from app.routes.guidance import Instruction, Pose, describe_route, next_instruction
from app.routes.plan import Leg, Planner, Route, item_extent, plan_route, target_point

__all__ = ["FloorMap", "Instruction", "Leg", "Planner", "Pose", "Route", "describe_route",
           "item_extent", "next_instruction", "plan_route", "target_point"]
