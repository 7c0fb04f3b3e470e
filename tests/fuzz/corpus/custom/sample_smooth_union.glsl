// type operation
// name SmoothUnion
// float_params k
// input_pins d1 d2
// default k 0.25
// range k 0.0001 1000000
// doc ProcSDF's smooth union of two inputs (polynomial smooth minimum over k).
float SmoothUnion( float d1, float d2, float k ) {
    float h = clamp( 0.5 + 0.5*(d2-d1)/k, 0.0, 1.0 );
    return mix( d2, d1, h ) - k*h*(1.0-h);
}
