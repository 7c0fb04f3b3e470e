// type primitive
// name Octahedron
// float_params s
// default s 1
// range s 0 1000000
// doc A regular octahedron with vertices at distance s on the axes (a bound, exact only on its faces' normals).
float Octahedron( in vec3 p, in float s)
{
  p = abs(p);
  return (p.x+p.y+p.z-s)*0.57735027;
}
