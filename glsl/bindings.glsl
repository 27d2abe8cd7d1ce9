// The descriptor-set convention (DESIGN.md), the single source of every binding number:
//   set 0  changes once per frame: camera and lights
//   set 1  changes per material: factors (binding 0) and one binding per map kind
//   push constants change per draw: model and normal matrices
// A variant declares only the maps its material has (HAS_* defines from the variant key).

#ifndef LIGHT_COUNT
#define LIGHT_COUNT 1
#endif
#define MAX_LIGHTS 8

struct DirectionalLight {
    vec4 direction;   // xyz: direction the light travels (world space, unit)
    vec4 diffuse;     // rgb: L_d
    vec4 specular;    // rgb: L_s
};

layout(set = 0, binding = 0, std140) uniform FrameUniforms {
    mat4 view;
    mat4 proj;
    vec4 camera_pos;     // xyz: eye in world space
    vec4 ambient_light;  // rgb: L_a
    DirectionalLight lights[MAX_LIGHTS];
} frame;

layout(set = 1, binding = 0, std140) uniform MaterialUniforms {
    vec4 diffuse_color;   // rgb: k_d factor
    vec4 specular_color;  // rgb: k_s, w: shininess (alpha)
    vec4 ambient_color;   // rgb: k_a
} material;

#ifdef HAS_DIFFUSE_MAP
layout(set = 1, binding = 1) uniform sampler2D diffuse_map;   // sRGB format: hardware decodes
#endif
#ifdef HAS_NORMAL_MAP
layout(set = 1, binding = 2) uniform sampler2D normal_map;    // UNORM format: never sRGB
#endif

layout(push_constant, std430) uniform DrawConstants {
    mat4 model;          // object -> world
    mat4 normal_matrix;  // inverse-transpose of model's upper 3x3, in a mat4 for alignment
} draw;
