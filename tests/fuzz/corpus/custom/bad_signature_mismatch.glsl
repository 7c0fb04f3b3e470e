// type primitive
// name Blob
// float_params a b

float Blob(vec3 p, float a)
{
    return length(p) - a;
}
