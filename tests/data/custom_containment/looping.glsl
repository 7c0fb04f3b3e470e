// type primitive
// name LoopingSphere
// float_params r
// default r 1
// exact
/// An exact sphere behind a loop of a million iterations: past lavapipe's 65,535, so the device
/// cuts every evaluation short (docs/RENDERING.md, "lavapipe's loop limit").
float LoopingSphere(vec3 p, float r) {
  for (int i = 0; i < 1000000; i++) {
    r += 1e-12;
  }
  return length(p) - r;
}
