// A composed chain of built-in transforms (translate, rotate*, scale): the generator multiplies
// the chain on the CPU in double and passes the world-to-local map as three rows of a 3x4 matrix.
// The distance is scaled back by the chain's uniform scale at the call site.
vec3 apply_similarity(vec3 p, vec4 row0, vec4 row1, vec4 row2) {
    vec4 h = vec4(p, 1.0);
    return vec3(dot(row0, h), dot(row1, h), dot(row2, h));
}
