#!/usr/bin/python3
"""Writes configs/ocio/luts/srgb_from_power.spi1d, the exact IEC 61966-2-1 sRGB
encoding behind a 1/2.4 power shaper, for the shipped OpenColorIO config.

Why a LUT: OCIO 2.1's ExponentWithLinearTransform (gamma 2.4, offset 0.055)
derives its breakpoint from the parameters and lands on the 1996 draft's
0.00304 rather than the standard's 0.0031308, up to 1e-5 away from the exact
curve. After the shaper y = x^(1/2.4) the standard curve is 1.055·y − 0.055
above the breakpoint (linear, so exact under linear interpolation) and
12.92·y^2.4 below it (nearly linear), so 8192 entries reproduce it to ~1e-7.
Run: /usr/bin/python3 scripts/make_ocio_luts.py
"""
import os

import numpy as np

N = 8192
y = np.linspace(0.0, 1.0, N)
x = y ** 2.4
encoded = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)

path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "configs", "ocio", "luts", "srgb_from_power.spi1d")
with open(path, "w") as f:
    f.write("Version 1\nFrom 0.0 1.0\nLength %d\nComponents 1\n{\n" % N)
    for v in encoded:
        f.write("%.9f\n" % v)
    f.write("}\n")
print("wrote", os.path.relpath(path))
