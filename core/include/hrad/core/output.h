// Umbrella of the output headers, kept for one release so that existing
// includes compile: include the header of the idea you use instead.
#pragma once

#include <hrad/core/image.h>
#include <hrad/core/interrupt.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/peak_memory.h>
#include <hrad/core/phase_timer.h>
