"""The benches' machine-speed yardstick: how fast this machine runs Python right now.

This VM's speed varies by up to a factor of two within an hour, so each bench
prints the median time of the plain ``PlantModel.step`` (defaults, no noise)
beside its figures, and the figures scaled to the VM's usual speed.
"""
import statistics
import time

#: The yardstick's value at this VM's usual speed (us), measured over many sessions (22-24 us).
USUAL = 23.0


def machine_speed() -> float:
    """Median time (us) of the plain ``PlantModel.step`` (defaults, no noise) over 7 x 2000 steps."""
    from gimbal_plant.model import PlantModel

    model, u = PlantModel(), (0.1, 0.2) + (0.0,) * 9
    times = []
    for _ in range(7):
        t0 = time.perf_counter()
        for k in range(2000):
            model.step(k * 0.001, 0.001, u)
        times.append((time.perf_counter() - t0) / 2000 * 1e6)
    return statistics.median(times)


def at_usual_speed(us: float, speed: float) -> float:
    """``us`` measured while the yardstick read ``speed`` (us), scaled to the usual speed."""
    return us * USUAL / speed
