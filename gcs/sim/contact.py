"""Whether a step ended on a surface, and how: a touchdown (gently, from above) or a crash
(anything else into a roof, a wall or the ground). Apart from the vehicle so the rule is one
function of the world and the motion, the same for every mode."""

from __future__ import annotations

from dataclasses import dataclass

from gcs.sim.kinematics import GoalKind, Kinematics
from gcs.sim.world import TOUCHDOWN_MAX_DESCENT_M_S, TOUCHDOWN_MAX_GROUND_SPEED_M_S, SimWorld


@dataclass(frozen=True)
class Contact:
    touched_down: bool = False  # on the surface now, having been in the air
    crash: str | None = None  # what was hit, where and how fast
    surface_m: float = 0.0


def contact(world: SimWorld, k: Kinematics, before_z_m: float, goal: GoalKind, is_plane: bool) -> Contact:
    """Settle ``k`` on the surface under it if it came down gently from above (a plane only
    when landing); otherwise name the crash. Nothing happens above the surface."""
    x, y, z = k.position_m
    surface = world.surface_m(x, y)
    if z > surface:
        return Contact(surface_m=surface)
    descent = -k.velocity_m_s[2]
    gentle = descent <= TOUCHDOWN_MAX_DESCENT_M_S and k.ground_speed_m_s <= TOUCHDOWN_MAX_GROUND_SPEED_M_S
    if is_plane:
        gentle = goal == GoalKind.LAND and descent <= TOUCHDOWN_MAX_DESCENT_M_S
    from_above = before_z_m >= surface - 0.05
    if k.on_ground or (gentle and from_above):
        k.position_m[2] = surface
        k.velocity_m_s[2] = 0.0
        if not is_plane:
            k.velocity_m_s[:] = 0.0
        touched = not k.on_ground
        k.on_ground = True
        return Contact(touched_down=touched, surface_m=surface)
    i = world.building_under(x, y)
    what = f"building {world.building_name(i)}" if i is not None and surface > 0.5 else "the ground"
    return Contact(
        crash=f"hit {what} at ({x:.1f}, {y:.1f}, {z:.1f}) m at {k.ground_speed_m_s:.1f} m/s",
        surface_m=surface,
    )
