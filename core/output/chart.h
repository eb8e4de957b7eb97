// The lecture's gamma test chart, generated in linear light: a ramp whose
// intensity rises linearly next to one whose code value does (intensity v^2.2,
// close to perceptually even), each as smooth and as stepped bands. Through a
// display transform it shows where a curve spends its codes and where 8-bit
// quantisation bands.
#pragma once

#include "core/output/image.h"

namespace shade {

/// Rows, top to bottom: perceptually even smooth, perceptually even in `steps`
/// steps, linear-intensity in steps, linear-intensity smooth. Intensities run
/// from 0 at the left to 1 at the right.
Image make_gamma_chart(int width, int height, int steps);

}  // namespace shade
