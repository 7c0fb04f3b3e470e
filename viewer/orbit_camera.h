// Orbit, pan and zoom of a scene Camera around its target, the way the viewer's mouse moves it.
// Pure functions of procsdf::Camera, so they are tested without a window (tests/test_viewer_support.cpp).
#pragma once

#include "procsdf/scene.h"

namespace procsdf::cli {

// Turns the camera around its target: `yaw` about the up axis, `pitch` towards or away from it
// (radians). The distance to the target is kept, and the pitch stops short of the poles so the
// view direction never becomes parallel to `up` (the loader would reject that camera).
void orbit_camera(Camera& camera, double yaw, double pitch);

// Moves position and target together across the view: `dx`, `dy` in fractions of the image
// height (a drag of the whole window height moves by the view's height at the target).
void pan_camera(Camera& camera, double dx, double dy);

// Moves towards the target (steps > 0) or away, by 10% of the distance per step.
void zoom_camera(Camera& camera, double steps);

}  // namespace procsdf::cli
