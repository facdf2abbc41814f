"""The main job (`make run`): the paper scenario under every fsapio controller, side by side.

All runs are scored in one frozen safety frame (calibrated on a plain-APF run of the
nominal geometry), so their safety columns are comparable.
"""

import time

import fsapio

CONTROLLERS = ("apf", "pso", "pio", "fsa-pio", "fsa-apf")
SHOWN = (
    "collisions",
    "conflicts",
    "drone_conflicts",
    "obstacle_conflicts",
    "min_separation",
    "min_obstacle_clearance",
    "arrival_time",
    "arrived_fraction",
    "path_length",
    "formation_error",
    "approach_rate",
    "potential_energy",
    "max_repulsive_force",
    "weighted_degree",
    "strength",
    "clustering",
    "safety_score",
    "zone_safe",
    "zone_alert",
    "zone_high_risk",
    "order",
    "safety",
    "union",
    "algebraic_connectivity",
    "stalled",
)


def main() -> None:
    scenario = fsapio.Scenario.paper(seed=0)
    frame = fsapio.simulate(fsapio.Scenario.paper(seed=0, perturbation=0.0), "apf").safety_model
    parameters = scenario.parameters()
    print(f"{scenario}: " + ", ".join(f"{k} = {v}" for k, v in parameters.items() if "sim." in k))
    results = {}
    for controller in CONTROLLERS:
        start = time.perf_counter()
        results[controller] = fsapio.simulate(scenario, controller, safety_model=frame)
        print(f"  {controller:8s} simulated in {time.perf_counter() - start:.3f} s")
    print(f"\n{'metric':24s}" + "".join(f"{c:>14s}" for c in CONTROLLERS))
    for name in SHOWN:
        row = "".join(f"{results[c].metrics[name]:14.4g}" for c in CONTROLLERS)
        print(f"{name:24s}{row}")


if __name__ == "__main__":
    main()
