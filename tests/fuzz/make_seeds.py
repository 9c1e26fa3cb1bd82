#!/usr/bin/env python3
"""Writes the seed corpus of the reader fuzz harness into DIR: every shipped scenario, sweep,
feasibility and CSV file and regression baseline, and hostile cases (nesting, huge values,
shell syntax in strings, absurd settings, overflowing intervals, 4 against 4.0, repeated keys,
damaged baselines, a CSV with a byte-order mark, a document cut by a NUL byte)."""
import json
import pathlib
import sys

out = pathlib.Path(sys.argv[1])
root = pathlib.Path(__file__).resolve().parents[2]
out.mkdir(parents=True, exist_ok=True)
for f in sorted((root / "scenarios").glob("*.json")) + sorted((root / "scenarios").glob("*.csv")):
    (out / f.name).write_bytes(f.read_bytes())
for f in sorted((root / "scenarios" / "regression_baseline").glob("*.json")):
    (out / ("baseline_" + f.name)).write_bytes(f.read_bytes())

base = {
    "object": {"lattice": {"nx": 3, "ny": 3, "nz": 3, "spacing_m": 0.01, "point_mass_kg": 1e-3,
                           "material": {"k1": 200.0, "c1": 2.0, "c2": 60.0}}},
    "fixed_nodes": {"face": "z-"},
    "loads": [{"type": "indenter", "nodes": {"face": "z+"}, "path": [[0, 0], [0.01, 0.001]]}],
    "time": {"dt_s": 1e-5, "duration_s": 0.01},
}
cases = {
    # 70,000 levels: the dump of a value this deep overflowed the stack.
    "deep_array.json": "[" * 70000 + "]" * 70000,
    "deep_value.json": '{"description": ' + "[" * 70000 + "]" * 70000 + "}",
    "deep_object.json": '{"a":' * 30000 + "1" + "}" * 30000,
    "huge_number.json": '{"object": {"lattice": {"nx": 1e400}}}',
    "huge_value_sweep.json": json.dumps({"base": base, "points": [{"description": "x" * 200000}]}),
    "backticks_sweep.json": json.dumps({
        "base": base, "points": [{"description": "`touch /tmp/x`\n$(touch /tmp/y)"}],
        "plots": [{"name": "p", "title": "`touch /tmp/z`", "x": "a", "y": "b"}]}),
    "newline_key_sweep.json": json.dumps({"base": base, "points": [{"time.dt_s\ntouch x #": 1}]}),
    "whole_numbers_sweep.json": json.dumps({
        "base": base, "axes": [{"key": "accelerator.element_units", "values": [4, 4.0, 8]}]}),
    "million_sweep.json": json.dumps({
        "base": base, "axes": {"accelerator.banks": list(range(1, 1001)),
                               "accelerator.element_units": list(range(1, 1001))}}),
    "huge_lattice.json": json.dumps(dict(base, object={"lattice": dict(
        base["object"]["lattice"], nx=368, ny=368, nz=368)})),
    "overrides.txt": "\n".join([
        "accelerator.adder_latency_cycles=4e9", "bus.clock_hz=1e-300",
        "accelerator.clock_hz=1e300", "dram.read_latency_ns=1e300",
        "output.probe_interval_s=1e300", "host.haptic_rate_hz=1e-300", "time.dt_s=1e-300",
        "loads.0.path.1.0=1e308", "loads.99.end_s=1", "object.lattice.nx=368",
        "description=" + "[" * 1000 + "]" * 1000]),
    "cheapest_feasibility.json": json.dumps({
        "base": base, "points": [{"accelerator.element_units": 2}], "deadlines_hz": [2e5],
        "cheapest_at_n": 1e12, "lattice_n": {"min": 3, "max": 4}}),
}
cases.update({
    "repeated_key.json": '{"time": {"dt_s": 1e-5}, "time": {"dt_s": 2e-5}}',
    "baseline_strings.json": json.dumps({"figures": {"hw.cycles_per_step": "NaN",
                                                     "timing.step_latency_s": "abc"}}),
    "baseline_array.json": "[1, 2, 3]",
    "baseline_no_figures.json": json.dumps({"case": "x", "figures": [1]}),
    "baseline_deep.json": '{"figures": ' + "[" * 100000 + "]" * 100000 + "}",
    "bom_curve.csv": "\ufeff" + "t_s,force_N,displacement_m\n0,1,0\n0.1,1,0.001\n0.2,1,0.002\n",
    # The JSON parser ends its input at a NUL: what follows it must not pass unread.
    "nul_cut.json": json.dumps(base) + "\0" + '{"time": 1, "time": " [\\]',
})
for name, text in cases.items():
    (out / name).write_bytes(text.encode("utf-8"))
