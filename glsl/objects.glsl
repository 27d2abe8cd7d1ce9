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
