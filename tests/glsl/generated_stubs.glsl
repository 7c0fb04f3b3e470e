// Stand-ins for the functions the generator writes per scene, so that each template in
// glsl_templates/ can be compiled and linked on its own by glslangValidator (tests/CMakeLists.txt).
Camera scene_camera() {
    return Camera(vec3(0.0), vec3(0.0, 0.0, -1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0), 0.5, 0.0, 1.0);
}
World scene_world() {
    return World(vec3(1.0), vec3(0.0));
}
AdaptiveSettings scene_adaptive() {
    return AdaptiveSettings(0.05, 16.0);
}
TraceSettings scene_settings() {
    return TraceSettings(4, 64, 100.0, 1u, 1e-4, 1.5, 1.0, true, true, vec4(0.0), vec4(0.0), vec4(0.0));
}
void scene_load_params() {
}
SceneHit scene_field(vec3 p, bool planes, int only) {
    return SceneHit(length(p) - 1.0, 0);
}
SceneHit scene_map(vec3 p) {
    return scene_field(p, true, -1);
}
int scene_normal_object(int hit_object) {
    return hit_object;
}
bool scene_plane_crossing(vec3 origin, vec3 direction, float footprint, float min_distance, out float t_near,
                          out float t_surface, out int object) {
    t_near = INFINITY;
    t_surface = INFINITY;
    object = -1;
    return true;
}
ScatterResult scatter_material(int object, vec3 position, vec3 normal, vec3 wo, bool inside, vec4 u) {
    return ScatterResult(vec3(0.0), normal, vec3(0.5), 1.0, true, false);
}
MaterialEval evaluate_material(int object, vec3 position, vec3 normal, vec3 wo, vec3 wi, bool inside) {
    return MaterialEval(vec3(0.1), 1.0);
}
vec3 material_albedo(int object) {
    return vec3(0.5);
}
int scene_light_count() {
    return 1;
}
SphereLight scene_light(int index) {
    return SphereLight(vec3(0.0, 3.0, 0.0), 0.5, vec3(4.0), 1);
}
int light_of_object(int object) {
    return object == 1 ? 0 : -1;
}
void scene_ray_interval(vec3 origin, vec3 direction, out float t_enter, out float t_exit) {
    t_enter = 0.0;
    t_exit = INFINITY;
}
float scene_ray_window(vec3 origin, vec3 direction, float t_start, float t_end, float margin_min,
                       float margin_slope) {
    return INFINITY;
}
int scene_bvh_size() {
    return 1;
}
void scene_bvh_node(int node, out vec4 box_center, out vec4 box_half) {
    box_center = vec4(0.0, 0.0, 0.0, intBitsToFloat(-1));
    box_half = vec4(1.0, 1.0, 1.0, 1.0);
}
float scene_object_distance(int object, vec3 p0) {
    return length(p0) - 1.0;
}
float generic_node_value(uint code, vec3 point, vec4 t1, vec4 t2, float s0, float s1, float value) {
    return length(point) - t1.x;
}
float generic_combine_value(uint code, float s0, float d, float value) {
    return min(s0, d);
}
