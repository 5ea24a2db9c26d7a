/* libfringe: the whole public API. See common.h for the library's rules. */
#ifndef FRINGE_FRINGE_H
#define FRINGE_FRINGE_H

#include "fringe/common.h"
#include "fringe/pattern.h"
#include "fringe/hsv.h"
#include "fringe/colour.h"
#include "fringe/decode.h"
#include "fringe/height.h"

#endif /* FRINGE_FRINGE_H */
