// type transform
// name Twist
// float_params turns_per_unit
// default turns_per_unit 0.25
// range turns_per_unit -4 4
// lipschitz 2.2
// doc Twists its input about the y axis: turns_per_unit full turns per unit of height. A twist
// doc stretches space by up to sqrt(1 + (2 pi t r)^2) at radius r, so the bound declared here
// doc holds for shapes within radius 1.2 at a quarter turn per unit; raise it for more.
vec3 Twist(vec3 p, float turns_per_unit) {
    float a = 6.28318530718 * turns_per_unit * p.y;
    float c = cos(a), s = sin(a);
    return vec3(c * p.x - s * p.z, p.y, s * p.x + c * p.z);
}
