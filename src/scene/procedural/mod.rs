//! Procedural surfaces: height fields, the colour maps that go with them, and normal maps
//! derived from heights.
//!
//! # Height fields and normal maps
//!
//! A *height field* gives, per texel, how far the surface stands out (0 = lowest, 1 =
//! highest). Lighting does not care about height itself but about its *slope*: a surface
//! rising to the right faces a little to the left. Writing the height as `h(x, y)`, the
//! unnormalised normal of that surface is `(−∂h/∂x, −∂h/∂y, 1)` in tangent space (x to
//! image-right, y to image-up, z out of the surface). [`normal_map_from_height`] estimates
//! the slopes with *central differences*, `(h[x+1] − h[x−1]) / 2` per texel, scales them by
//! a `strength` (how many texels one unit of height spans — the bump's steepness) and stores
//! the unit normal in a tangent-space normal map. That map is what the renderer samples; the
//! geometry stays flat, yet the lighting shows every bevel.
//!
//! # Conventions
//!
//! * Rows grow *downwards* (row 0 is v = 0, the image top), but tangent-space +y is
//!   image-*up*, so `∂h/∂y_up = −(∂h/∂row)`.
//! * Encoding: `texel = round((n · 0.5 + 0.5) · 255)`, decoded as `n = 2 · texel / 255 − 1`
//!   ([`encode_normal`], [`decode_normal`]); a flat texel is `(128, 128, 255)`.
//! * Everything tiles: differences wrap around the image edges, and every pattern is
//!   periodic over the image, so a map repeated across a wall shows no seams.
//!
//! # Determinism
//!
//! "Noise" here is an integer hash of lattice coordinates, not a random-number generator:
//! the same call gives the same bytes on every machine, so reference images stay valid.
//!
//! # What else is here
//!
//! The built-in teaching scenes ([`super::builtin`]) need one small generator per technique:
//!
//! * **Colour maps** (sRGB): [`planet_diffuse`], [`tile_diffuse`], [`uv_grid`] (a checker
//!   with a letter–digit label per cell, so orientation and seams are visible),
//!   [`wrap_test`] (an asymmetric "F" with a different colour on each border),
//!   [`leaf_diffuse`] (its alpha is the leaf's outline), [`text_label`].
//! * **Specular colour and gloss**: [`tile_specular`] (shiny tiles, dull grout),
//!   [`brick_specular`], [`gloss_bands`] / [`gloss_band_labels`], [`dimple_gloss`]. Gloss is
//!   data (UNORM, `α = 2^(11·g)`), specular colour is colour (sRGB).
//! * **Emission** (sRGB): [`emission_text`] — glowing lettering on black.
//! * **Opacity** (UNORM): [`fence_alpha`].
//! * **Heights**: [`tile_height`], [`emboss_height`]; [`sphere_object_normal_map`] turns a
//!   height into an *object-space* normal map for [`super::shapes::uv_sphere`] that decodes
//!   to the same normals as the tangent-space map of the same height.
//! * **Light maps**: [`bake_light_map`], a small analytic bake (one point light with soft
//!   sphere shadows, ambient with soft corner and contact occlusion) into a texel atlas,
//!   stored as float ([`light_map_float`]) or sRGB ([`light_map_srgb`]).
//! * **Environment**: [`sky_cube`], a gradient sky with a sun disc over a gridded ground, as
//!   a six-face cube map; [`cube_face_direction`] and [`cube_face_uv`] document and
//!   implement the face orientation convention.
//!
//! Lettering uses a built-in 5 × 7 pixel font (A–Z, 0–9 and a few signs).

mod common;
mod light_map;
mod normal_map;
mod patterns;
mod sky;
mod surfaces;
#[cfg(test)]
mod testing;
mod text;

pub use light_map::{Bake, BakeSurface, bake_light_map, light_map_float, light_map_srgb};
pub use normal_map::{
    decode_normal, encode_normal, height_texture, normal_map_from_height, sphere_frame, sphere_object_normal_map,
};
pub use patterns::{fence_alpha, gloss_band_labels, gloss_bands, leaf_diffuse, uv_grid, wrap_test};
pub use sky::{
    SUN_ANGULAR_RADIUS, cube_face_direction, cube_face_uv, face_direction, sky_cube, sky_radiance, sky_sun_direction,
};
pub use surfaces::{
    brick_diffuse, brick_height, brick_specular, dimple_diffuse, dimple_gloss, dimple_height, peened_height,
    planet_diffuse, tile_diffuse, tile_height, tile_specular,
};
pub use text::{emboss_height, emission_text, text_label};
