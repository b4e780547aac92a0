// QuadStack — umbrella header. Include this to get the whole public API.
#pragma once

#include "qs/attributes.h"
#include "qs/codec.h"
#include "qs/geo.h"
#include "qs/georef.h"
#include "qs/io.h"
#include "qs/layout.h"
#include "qs/quadstack.h"
#include "qs/sbr.h"
#include "qs/source.h"
#include "qs/status.h"
#include "qs/surface.h"
#include "qs/version.h"
#include "qs/volume.h"
