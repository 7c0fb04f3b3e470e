// type primitive
// name Mandelbulb
// float_params Iterations Bailout Power
/// The Mandelbulb of ProcSDF's report, unchanged but for the annotations below (ours; ProcSDF
/// ignores them): defaults, and the ball that holds the set.
// default Iterations 8
// default Bailout 2
// default Power 8
// range Iterations 1 64
// bounding_sphere 1.2
// doc The Mandelbulb fractal (distance estimate 0.5 log(r) r / dr).
float Mandelbulb(in vec3 pos, in float Iterations, in float Bailout, in float Power) {
	vec3 z = pos;
	float dr = 1.0;
	float r = 0.0;
	for (int i = 0; i < Iterations ; i++) {
		r = length(z);
		if (r>Bailout) break;

		// convert to polar coordinates
		float theta = acos(z.z/r);
		float phi = atan(z.y,z.x);
		dr =  pow( r, Power-1.0)*Power*dr + 1.0;

		// scale and rotate the point
		float zr = pow( r,Power);
		theta = theta*Power;
		phi = phi*Power;

		// convert back to cartesian coordinates
		z = zr*vec3(sin(theta)*cos(phi), sin(phi)*sin(theta), cos(theta));
		z+=pos;
	}
	return 0.5*log(r)*r/dr;
}
