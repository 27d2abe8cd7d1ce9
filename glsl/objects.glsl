// The drawn object's transforms, for vertex shaders: one element per instance of the frame's
// object buffer (firstInstance selects the draw's objects). They come in as instance-rate
// vertex attributes rather than a storage buffer indexed by gl_InstanceIndex: the vertex fetch
// loads an instance's matrices once for a whole batch of vertices, where the buffer read would
// gather them again for every vertex.
layout(location = LOCATION_MODEL) in mat4 in_model;                 // object -> eye space
#ifndef OBJECTS_MODEL_ONLY   // (the shadow pass reads positions only)
// The inverse-transpose of the model's 3x3; [3][3]: the mirror sign (+1 / -1); [3][0]: 1 when
// the object receives shadows, else 0.
layout(location = LOCATION_NORMAL_MATRIX) in mat4 in_normal_matrix;
#endif

// Point p of the object in eye space. The model matrix is affine (Scene::validate checks its
// last row is 0 0 0 1), which the compiler cannot know: written out, the product is 9
// multiplies and 3 adds rather than a 4x4's 16 and 12, and the projection after it sees w = 1.
// The same products: the built-in scenes render bit-identical, or within 1/255 at a few
// pixels where the compiler fuses the sums differently.
vec3 eye_position(vec3 p) {
    return mat3(in_model) * p + in_model[3].xyz;
}
