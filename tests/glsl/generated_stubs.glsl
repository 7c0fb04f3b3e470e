// Stand-ins for the functions the generator writes per scene, so that each template in
// glsl_templates/ can be compiled and linked on its own by glslangValidator (tests/CMakeLists.txt).
Camera scene_camera() {
    return Camera(vec3(0.0), vec3(0.0, 0.0, -1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0), 0.5, 0.0, 1.0);
}
World scene_world() {
    return World(vec3(1.0), vec3(0.0));
}
TraceSettings scene_settings() {
    return TraceSettings(4, 64, 100.0, 1u, 1e-4);
}
SceneHit scene_map(vec3 p) {
    return SceneHit(length(p) - 1.0, 0);
}
ScatterResult scatter_material(int object, vec3 normal, vec3 wo, bool inside, vec4 u) {
    return ScatterResult(vec3(0.0), normal, vec3(0.5), true);
}
