#ifndef PROCSDF_SKY_GLSL
#define PROCSDF_SKY_GLSL
#include "common.glsl"
// The sky: a vertical gradient from sky_bottom (looking down) to sky_top (looking up).
vec3 sky_radiance(World world, vec3 direction) {
    float t = clamp(0.5 * (direction.y + 1.0), 0.0, 1.0);
    return mix(world.sky_bottom, world.sky_top, t);
}

#endif  // PROCSDF_SKY_GLSL
