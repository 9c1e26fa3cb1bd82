#!/usr/bin/env python3
"""Writes scenarios/measured_creep.csv: a SYNTHETIC creep curve in the format of a compression
tester's export, for the example in docs/objects.md. It is not a measurement.

A 1 N force is applied at t = 0 and held for 2 s on one three-element element with
k1 = 100 N/m, c1 = 10 N s/m, c2 = 50 N s/m (model.md's creep example); the displacement is
model.md's closed form F/k1 (1 - exp(-k1 t/c1)) + F t/c2 plus Gaussian noise of 1 % of its
range (seed 13), and the force carries noise of 0.2 % of its value, as a load cell's would.
"""
import math
import os
import random

K1, C1, C2, FORCE_N, END_S, SAMPLES = 100.0, 10.0, 50.0, 1.0, 2.0, 201

rng = random.Random(13)
times = [END_S * i / (SAMPLES - 1) for i in range(SAMPLES)]
clean = [FORCE_N / K1 * (1 - math.exp(-K1 * t / C1)) + FORCE_N * t / C2 for t in times]
noise = 0.01 * (max(clean) - min(clean))
path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "measured_creep.csv")
with open(path, "w") as out:
    out.write("t_s,force_N,displacement_m\n")
    for t, x in zip(times, clean):
        x_measured = 0.0 if t == 0 else x + rng.gauss(0.0, noise)  # tared at the start
        f_measured = FORCE_N * (1 + rng.gauss(0.0, 0.002))
        out.write(f"{t:.4f},{f_measured:.5f},{x_measured:.7f}\n")
