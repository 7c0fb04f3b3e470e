#ifndef PROCSDF_COMMON_GLSL
#define PROCSDF_COMMON_GLSL
// Types shared by the templates, and prototypes of the functions the generator writes for each
// scene (their bodies depend on the scene's graph and parameter block).

const float PI = 3.14159265358979323846;
const float INFINITY = 1.0 / 0.0;

struct Camera {
    vec3 position;
    vec3 forward;       // unit
    vec3 right;         // unit
    vec3 up;            // unit, true up
    float tan_half_fov; // tan(fov_y / 2)
    float aperture;     // lens diameter; 0 = pinhole
    float focus_distance;
};

struct World {
    vec3 sky_top;     // radiance looking straight up (sky_strength folded in)
    vec3 sky_bottom;  // radiance looking straight down
};

struct TraceSettings {
    int max_bounces;
    int max_steps;
    float max_distance;
    uint seed;
    float min_hit_distance;  // the hit threshold near the camera, relative to the scene's scale
    float relaxation;        // over-relaxation of sphere-tracing steps; 1 is plain sphere tracing
    float footprint_scale;   // 1: the hit threshold grows with the pixel's footprint; 0: fixed
    bool russian_roulette;   // terminate paths at random after a few bounces (unbiased)
    bool next_event_estimation;  // sample lights directly, combined with MIS
    vec4 debug_bounces_color;    // w > 0: a path cut by max_bounces returns rgb
    vec4 debug_distance_color;   // w > 0: a ray passing max_distance returns rgb
    vec4 debug_steps_color;      // w > 0: a ray out of steps returns rgb
};

// Adaptive sampling: a pixel stops once the standard error of its mean is under `threshold`
// relative to the mean; tested from min_samples on. threshold 0 is off.
struct AdaptiveSettings {
    float threshold;
    float min_samples;
};

struct SceneHit {
    float distance;  // signed distance of the closest object
    int object;      // its index in the scene's objects list
};

// What a material does with a ray arriving at a surface point.
struct ScatterResult {
    vec3 emission;   // radiance the surface emits towards the viewer
    vec3 direction;  // the continuing ray's direction (unit), when scattered
    vec3 weight;     // throughput factor: f * cos / pdf (for a delta choice, its weight)
    float pdf;       // solid-angle density of `direction`; unused when specular
    bool scattered;  // false: the path ends here
    bool specular;   // chosen from a delta distribution: no light sampling, no MIS at this vertex
};

// A material's response to a given pair of directions, for next-event estimation and MIS.
struct MaterialEval {
    vec3 f_cos;  // BSDF times |cos| at wi
    float pdf;   // the density scatter_material would sample wi with
};

// An emissive sphere the integrator samples directly (recognised by the generator through any
// chain of translate, rotate and uniform scale above a sphere).
struct SphereLight {
    vec3 center;
    float radius;
    vec3 radiance;
    int object;
};

Camera scene_camera();
World scene_world();
TraceSettings scene_settings();
AdaptiveSettings scene_adaptive();
SceneHit scene_map(vec3 p);
// Copies the parameter block's single values into private variables, which the scene's code
// reads: every kernel calls it first (the generator's field(), core/src/generator_base.cpp,
// says why).
void scene_load_params();
// The field the tracer marches: scene_map's, less the planes met by intersection
// (scene_plane_crossing) unless `planes`; with `only` an object (not -1), that object's alone.
SceneHit scene_field(vec3 p, bool planes, int only);
// The object whose field alone a hit's normal is the gradient of (`only`), or -1: the whole
// scene's (without culling).
int scene_normal_object(int hit_object);
// The part of a ray where the scene can be hit at all (t_enter > t_exit: nowhere).
void scene_ray_interval(vec3 origin, vec3 direction, out float t_enter, out float t_exit);
// The tracer's list of what a ray can meet, gathered at t_start for the ray up to t_end: with a
// hierarchy, the objects whose bounds (grown by max(margin_min, margin_slope * t)) the ray
// enters, and how far along it that list holds (the tracer gathers again there). Without one
// there is nothing to gather: INFINITY.
float scene_ray_window(vec3 origin, vec3 direction, float t_start, float t_end, float margin_min,
                       float margin_slope);
// With culling, objects that are planes (under built-in transforms) are met by intersection:
// t_near is where the ray first comes within the hit threshold max(min_distance, footprint * t)
// of one (INFINITY: never), t_surface where it crosses that plane, object the plane's. Returns
// whether the ray starts outside every such plane; only then do the others hold.
bool scene_plane_crossing(vec3 origin, vec3 direction, float footprint, float min_distance, out float t_near,
                          out float t_surface, out int object);
// position: the surface point (custom materials may pattern by it); normal: unit, facing the side the ray came from; wo: unit, towards where the ray came from;
// inside: the ray travels inside the object (it entered through a transmission); u: four
// uniform random numbers in [0, 1). A direction below the normal's plane crosses the surface.
ScatterResult scatter_material(int object, vec3 position, vec3 normal, vec3 wo, bool inside, vec4 u);
MaterialEval evaluate_material(int object, vec3 position, vec3 normal, vec3 wo, vec3 wi, bool inside);
// The material's base colour, for the albedo view.
vec3 material_albedo(int object);
// Lights: how many, each one, and which light an object is (-1: none).
int scene_light_count();
SphereLight scene_light(int index);
int light_of_object(int object);

#endif  // PROCSDF_COMMON_GLSL
