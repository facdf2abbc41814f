"""The worker of ``test_hostile_properties``: reads one hostile call per line (JSON) on
stdin, makes it, and answers one JSON line: ``{"outcome": "ok"}`` or the exception's
class, whether it is in fsapio's error tree, and its message. It runs under the memory
cap the parent sets (``resource.setrlimit``, given as argv[1] bytes), so an allocation
beyond it shows as a ``MemoryError`` here or as the death of this process — which the
parent reports as an abort."""

from __future__ import annotations

import base64
import json
import resource
import sys
from typing import Any

import numpy as np

import fsapio

FRAME = fsapio.SafetyModel.fit(np.random.default_rng(0).random((20, 8)))
MAX_FLOWN_STEPS = 400  # a call that would fly longer is built, not flown (time bound)


def _array(spec: Any) -> Any:
    if isinstance(spec, dict) and "shape" in spec:
        flat = np.array(spec["values"], dtype=float)
        size = int(np.prod(spec["shape"]))
        return np.resize(flat, size).reshape(spec["shape"]) if size else np.zeros(spec["shape"])
    return spec


def _scenario(args: dict[str, Any]) -> fsapio.Scenario:
    s = fsapio.Scenario.antipodal(int(args.get("n", 4)), float(args.get("radius", 200.0)))
    return s.with_parameters({k: v for k, v in args.get("parameters", {}).items()})


def _short(s: fsapio.Scenario) -> bool:
    p = s.parameters()
    return round(p["sim.duration"] / p["sim.dt"]) <= MAX_FLOWN_STEPS


def call(kind: str, args: dict[str, Any]) -> None:
    if kind == "parameters":
        fsapio.Scenario.paper().with_parameters(args["parameters"])
    elif kind == "builder":
        fsapio.Scenario.named(args["name"], **args["options"])
    elif kind == "arrays":
        fsapio.Scenario(
            _array(args["positions"]),
            goals=_array(args["goals"]),
            radii=_array(args.get("radii")),
            parameters=args.get("parameters"),
        )
    elif kind == "simulate":
        s = _scenario(args)
        if _short(s):
            fsapio.simulate(
                s,
                args["controller"],
                seed=args["seed"],
                safety_model=FRAME,
                record_every=args["record_every"],
            )
    elif kind == "step":
        s = _scenario(args)
        sim = fsapio.Simulation(s, args["controller"], safety_model=FRAME)
        sim.step(args["steps"])
    elif kind == "indicators":
        fsapio.indicators(_array(args["positions"]), _array(args["velocities"]), **args["options"])
    elif kind == "frame":
        data = json.loads(FRAME.to_json())
        field, index, value = args["field"], args["index"], args["value"]
        if isinstance(data.get(field), list) and data[field]:
            target = data[field]
            while isinstance(target[index % len(target)], list):
                target = target[index % len(target)]
            target[index % len(target)] = value
        else:
            data[field] = value
        fsapio.SafetyModel.from_json(json.dumps(data))
    elif kind == "npz":
        raw = bytearray(base64.b64decode(RESULT))
        for offset, byte in args["edits"]:
            raw[offset % len(raw)] = byte
        path = args["path"]
        with open(path, "wb") as handle:
            handle.write(bytes(raw[: args["keep"] % (len(raw) + 1)] if args["cut"] else raw))
        fsapio.load(path)
    elif kind == "compare":
        fsapio.compare(
            _scenario({"n": 3, "parameters": {"sim.duration": 0.5}}),
            ["apf"],
            runs=args["runs"],
            safety_model=FRAME,
            seed=args["seed"],
        )
    else:
        raise AssertionError(kind)


def _result_bytes() -> str:
    s = fsapio.Scenario.antipodal(3).with_parameters({"sim.duration": 1.0})
    result = fsapio.simulate(s, "apf", record_every=5, safety_model=FRAME)
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as folder:
        path = result.save(Path(folder) / "r.npz")
        return base64.b64encode(path.read_bytes()).decode()


RESULT = _result_bytes()


def main() -> None:
    cap = int(sys.argv[1])
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    print(json.dumps({"ready": True}), flush=True)
    for line in sys.stdin:
        request = json.loads(line)
        try:
            call(request["kind"], request["args"])
            answer: dict[str, Any] = {"outcome": "ok"}
        except Exception as error:
            answer = {
                "outcome": "error",
                "type": type(error).__name__,
                "tree": isinstance(error, fsapio.FsapioError),
                "builtin": type(error).__module__ == "builtins",
                "message": str(error)[:300],
            }
        print(json.dumps(answer), flush=True)


if __name__ == "__main__":
    main()
