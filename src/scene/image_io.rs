//! Image files → [`Texture`]s: PNG, JPEG and OpenEXR through the `image` crate.
//!
//! # Which texel format a file becomes
//!
//! A texture is either RGBA8 (with [`ColorSpace::Srgb`] or [`ColorSpace::Linear`] deciding
//! how its bytes are decoded) or linear RGBA32F ([`ColorSpace::Float`]). An OpenEXR file
//! always becomes a float texture, whatever colour space was asked for, because its values are
//! linear and may exceed 1 — squeezing them into bytes would clip the highlights an HDR
//! environment exists for. A PNG or JPEG asked for as [`ColorSpace::Float`] is converted to
//! floats *as stored* (bytes / 255, no sRGB decoding): Float means "linear data".
//! A 16-bit PNG asked for as [`ColorSpace::Linear`] (a baked normal or height map) becomes a
//! float texture too, `value / 65535` exactly: squeezing it into bytes would throw away the
//! precision it was written for. A 16-bit sRGB image (a photograph) is scaled to 8 bits, like
//! the sRGB formats it is sampled through.
//!
//! The caller passes the colour space because the file cannot tell: a PNG normal map and a PNG
//! photograph look the same on disk, but decoding the normal map as sRGB would bend every
//! normal (see [`ColorSpace`]).
//!
//! # Orientation
//!
//! Row 0 of a texture is the image's top row, addressed by v = 0 — how image files store
//! pixels and how Vulkan addresses texture memory, so no flip happens here. (OBJ's `vt`
//! counts v from the bottom; the OBJ loader flips its texture coordinates instead.)
//!
//! # Cube maps
//!
//! A cube map is six square faces in Vulkan's layer order +X, −X, +Y, −Y, +Z, −Z, each face
//! stored as the graphics APIs define it (the orientation produced by the usual cube-map
//! tools; see [`load_cube_cross`] for the layout of a single-image cross).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use image::{DynamicImage, ImageFormat, ImageReader};

use super::{ColorSpace, Texture};
use crate::Error;

/// Face names in layer order, for error messages.
const FACE_NAMES: [&str; 6] = ["+X", "-X", "+Y", "-Y", "+Z", "-Z"];

/// Loads a PNG, JPEG or OpenEXR file as a 2D texture.
///
/// EXR files, and any file when `color_space` is [`ColorSpace::Float`], become float
/// textures (see the module docs), and so do 16-bit images asked for as linear data;
/// everything else becomes RGBA8 in `color_space`. Grey, grey-alpha and RGB images are
/// expanded to RGBA (alpha 1); 16-bit sRGB channels are scaled to 8.
///
/// Errors: `PATH: cannot open texture: …` for a file that cannot be opened,
/// `PATH: cannot decode texture: …` for a corrupt or unsupported one, and
/// `PATH: texture holds a non-finite value` for an EXR with NaN or infinity.
pub fn load_texture(path: &Path, color_space: ColorSpace) -> crate::Result<Texture> {
    let image = decode(path)?;
    texture_from_image(path, image.0, image.1, color_space)
}

/// Opens and decodes `path`; returns the image and whether it is an EXR (float) file.
fn decode(path: &Path) -> crate::Result<(DynamicImage, bool)> {
    let file = crate::scene::open_input(path).map_err(|e| Error::input(path, format!("cannot open texture: {e}")))?;
    // The format the extension names, unless the content says otherwise (as `ImageReader::open`).
    let mut reader = ImageReader::new(std::io::BufReader::new(file));
    if let Ok(format) = ImageFormat::from_path(path) {
        reader.set_format(format);
    }
    let reader = reader.with_guessed_format().map_err(|e| Error::input(path, format!("cannot read texture: {e}")))?;
    let is_exr = reader.format() == Some(ImageFormat::OpenExr);
    let image = reader.decode().map_err(|e| Error::input(path, format!("cannot decode texture: {e}")))?;
    Ok((image, is_exr))
}

/// Converts a decoded image to a texture named after `path`.
fn texture_from_image(
    path: &Path,
    image: DynamicImage,
    is_exr: bool,
    color_space: ColorSpace,
) -> crate::Result<Texture> {
    let name = path.display().to_string();
    let (width, height) = (image.width(), image.height());
    let sixteen_bit = matches!(
        image,
        DynamicImage::ImageLuma16(_)
            | DynamicImage::ImageLumaA16(_)
            | DynamicImage::ImageRgb16(_)
            | DynamicImage::ImageRgba16(_)
    );
    if is_exr || color_space == ColorSpace::Float || (sixteen_bit && color_space == ColorSpace::Linear) {
        let rgba = image.into_rgba32f().into_raw();
        if rgba.iter().any(|v| !v.is_finite()) {
            return Err(Error::input(path, "texture holds a non-finite value (NaN or infinity)"));
        }
        let texture = Texture::new_float(name, width, height, rgba);
        // A 16-bit linear PNG holds k/65535 exactly: 16-bit UNORM on the GPU, half of f32's
        // memory.
        let texture = if sixteen_bit && !is_exr && color_space == ColorSpace::Linear {
            texture.and_then(Texture::quantized_to_unorm16)
        } else {
            texture
        };
        return texture.map_err(|e| Error::input(path, e.to_string()));
    }
    Texture::new(name, width, height, image.into_rgba8().into_raw(), color_space)
        .map_err(|e| Error::input(path, e.to_string()))
}

/// Loads a cube map from six files in Vulkan's layer order +X, −X, +Y, −Y, +Z, −Z.
///
/// The faces must be square, all of one size and of one kind (all EXR or none): the error
/// names the face file that differs from the first.
pub fn load_cube(paths: &[PathBuf; 6], color_space: ColorSpace) -> crate::Result<Texture> {
    let mut faces = Vec::with_capacity(6);
    for (i, path) in paths.iter().enumerate() {
        let face = load_texture(path, color_space)?;
        check_face(path, i, &face, faces.first())?;
        faces.push(face);
    }
    let faces: [Texture; 6] = faces.try_into().map_err(|_| Error::invalid("cube map", "expected six faces"))?;
    Texture::cube(format!("cube {}", paths[0].display()), faces)
}

/// Checks that `face` (layer `i`, from `path`) is square and matches the first face.
fn check_face(path: &Path, i: usize, face: &Texture, first: Option<&Texture>) -> crate::Result<()> {
    if face.width != face.height {
        let msg = format!("cube face {} is {}x{}; faces must be square", FACE_NAMES[i], face.width, face.height);
        return Err(Error::input(path, msg));
    }
    if let Some(f) = first {
        if f.width != face.width || f.color_space != face.color_space {
            let msg = format!(
                "cube face {} is {}x{} {:?} but face +X is {}x{} {:?}; all six must match",
                FACE_NAMES[i], face.width, face.height, face.color_space, f.width, f.height, f.color_space
            );
            return Err(Error::input(path, msg));
        }
    }
    Ok(())
}

/// Where a face sits in a cross image: column, row (in face-sized cells), rotated by 180°.
type Cell = (u32, u32, bool);

/// Horizontal cross, 4 × 3 cells, faces in layer order (+X, −X, +Y, −Y, +Z, −Z).
const HORIZONTAL: [Cell; 6] =
    [(2, 1, false), (0, 1, false), (1, 0, false), (1, 2, false), (1, 1, false), (3, 1, false)];
/// Vertical cross, 3 × 4 cells, faces in layer order.
const VERTICAL: [Cell; 6] = [(2, 1, false), (0, 1, false), (1, 0, false), (1, 2, false), (1, 1, false), (1, 3, true)];

/// Loads a cube map stored as one cross-shaped image, horizontal (4:3) or vertical (3:4).
///
/// ```text
/// horizontal (4 × 3 cells)        vertical (3 × 4 cells)
///      .  +Y   .   .                   .  +Y   .
///     -X  +Z  +X  -Z                  -X  +Z  +X
///      .  -Y   .   .                   .  -Y   .
///                                      .  -Z*  .      * rotated by 180°
/// ```
///
/// This is the layout cube-map tools (AMD CubeMapGen, cmft, Blender) write: the cube unfolded
/// around the +Z face, every cell already in the orientation the graphics APIs expect of that
/// face, so the cells are copied as they are. The one exception is the vertical cross's −Z
/// cell: folded down under −Y it hangs upside down, so it is rotated by 180° on the way out.
/// The layout is recognised from the aspect ratio; the width must split into whole cells.
pub fn load_cube_cross(path: &Path, color_space: ColorSpace) -> crate::Result<Texture> {
    let image = load_texture(path, color_space)?;
    let (w, h) = (image.width, image.height);
    let (cells, size) = if w * 3 == h * 4 && w % 4 == 0 {
        (&HORIZONTAL, w / 4)
    } else if w * 4 == h * 3 && w % 3 == 0 {
        (&VERTICAL, w / 3)
    } else {
        let msg = format!(
            "cube cross is {w}x{h}; expected a 4:3 horizontal or 3:4 vertical cross of square faces \
             (for example {0}x{1} or {1}x{0})",
            4 * 256,
            3 * 256
        );
        return Err(Error::input(path, msg));
    };
    let faces = cells.map(|cell| cut_face(&image, cell, size));
    Texture::cube(image.name.clone(), faces).map_err(|e| Error::input(path, e.to_string()))
}

/// Copies one `size` × `size` cell out of a cross image into a face of the same texel kind.
fn cut_face(image: &Texture, (col, row, rotate): Cell, size: u32) -> Texture {
    let (x0, y0) = (col * size, row * size);
    let rgba8 = cut(&image.rgba8, image.width, x0, y0, size, rotate);
    let rgba32f = cut(&image.rgba32f, image.width, x0, y0, size, rotate);
    Texture {
        name: image.name.clone(),
        width: size,
        height: size,
        layers: 1,
        rgba8,
        rgba32f,
        color_space: image.color_space,
        mips: image.mips,
        unorm16: image.unorm16,
    }
}

/// The RGBA texels of the `size`-square block at (`x0`, `y0`) of a `width`-wide image,
/// optionally rotated by 180° (rows and columns reversed).
/// An empty `texels` (the unused one of a texture's two texel vectors) gives an empty result.
fn cut<T: Copy>(texels: &[T], width: u32, x0: u32, y0: u32, size: u32, rotate: bool) -> Vec<T> {
    if texels.is_empty() {
        return Vec::new();
    }
    let (width, x0, y0, size) = (width as usize, x0 as usize, y0 as usize, size as usize);
    let mut out = Vec::with_capacity(size * size * 4);
    for y in 0..size {
        for x in 0..size {
            let (sx, sy) = if rotate { (size - 1 - x, size - 1 - y) } else { (x, y) };
            let i = ((y0 + sy) * width + x0 + sx) * 4;
            out.extend_from_slice(&texels[i..i + 4]);
        }
    }
    out
}

/// The stand-in for a texture that cannot be loaded: an 8 × 8 magenta and black checker,
/// impossible to mistake for real content. Used when missing textures are allowed
/// ([`super::obj::MissingTextures::Checker`]), so a model with a broken texture path can
/// still be looked at.
pub fn checker(name: &str, color_space: ColorSpace) -> Texture {
    const N: u32 = 8;
    let magenta = |x: u32, y: u32| (x + y).is_multiple_of(2);
    let name = format!("checker for {name}");
    let mut texture = Texture::solid(name, [0, 0, 0, 255], color_space);
    texture.width = N;
    texture.height = N;
    let texels = (0..N * N).map(|i| magenta(i % N, i / N));
    if color_space == ColorSpace::Float {
        texture.rgba8.clear();
        texture.rgba32f = texels.flat_map(|m| if m { [1.0, 0.0, 1.0, 1.0] } else { [0.0, 0.0, 0.0, 1.0] }).collect();
    } else {
        texture.rgba8 = texels.flat_map(|m| if m { [255, 0, 255, 255] } else { [0, 0, 0, 255] }).collect();
    }
    texture
}

/// A cube map whose six faces are [`checker`]s.
pub fn checker_cube(name: &str, color_space: ColorSpace) -> crate::Result<Texture> {
    Texture::cube(format!("checker cube for {name}"), std::array::from_fn(|_| checker(name, color_space)))
}

/// Loaded textures by file and colour space, so a file used by several maps or materials is
/// decoded, stored and uploaded once (the renderer shares uploads by `Arc`).
#[derive(Default)]
pub(crate) struct TextureCache {
    textures: HashMap<(PathBuf, ColorSpace), Arc<Texture>>,
    cubes: HashMap<(Vec<PathBuf>, ColorSpace), Arc<Texture>>,
    /// Normal maps prepared for specular anti-aliasing, one per file, so the materials that
    /// share a file share one texture (and one upload).
    normal_maps: HashMap<PathBuf, Arc<Texture>>,
}

impl TextureCache {
    /// [`load_texture`], remembered.
    pub(crate) fn texture(&mut self, path: &Path, color_space: ColorSpace) -> crate::Result<Arc<Texture>> {
        let key = (path.to_path_buf(), color_space);
        if let Some(t) = self.textures.get(&key) {
            return Ok(t.clone());
        }
        let texture = Arc::new(load_texture(path, color_space)?);
        self.textures.insert(key, texture.clone());
        Ok(texture)
    }

    /// The texture of a normal map (linear), prepared for specular anti-aliasing
    /// ([`Texture::with_normal_spread`], xyz encoding), remembered.
    pub(crate) fn normal_map(&mut self, path: &Path) -> crate::Result<Arc<Texture>> {
        if let Some(t) = self.normal_maps.get(path) {
            return Ok(t.clone());
        }
        // A file also read as a data map is copied; one read only as a normal map is not.
        let texture = match self.textures.get(&(path.to_path_buf(), ColorSpace::Linear)) {
            Some(t) => (**t).clone(),
            None => load_texture(path, ColorSpace::Linear)?,
        };
        let prepared = Arc::new(texture.with_normal_spread(super::NormalEncoding::Xyz));
        self.normal_maps.insert(path.to_path_buf(), prepared.clone());
        Ok(prepared)
    }

    /// [`load_cube`] (six paths) or [`load_cube_cross`] (one path), remembered.
    pub(crate) fn cube(&mut self, paths: &[PathBuf], color_space: ColorSpace) -> crate::Result<Arc<Texture>> {
        let key = (paths.to_vec(), color_space);
        if let Some(t) = self.cubes.get(&key) {
            return Ok(t.clone());
        }
        let cube = match paths {
            [cross] => load_cube_cross(cross, color_space)?,
            _ => {
                let six: &[PathBuf; 6] = paths
                    .try_into()
                    .map_err(|_| Error::invalid("cube map", format!("{} face files given; expected 6", paths.len())))?;
                load_cube(six, color_space)?
            }
        };
        let cube = Arc::new(cube);
        self.cubes.insert(key, cube.clone());
        Ok(cube)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh, empty directory for one test.
    fn temp_dir(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lamina-image-io-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Writes an RGBA8 PNG whose texel (x, y) is `f(x, y)`.
    fn write_png(path: &Path, w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 4]) {
        image::RgbaImage::from_fn(w, h, |x, y| image::Rgba(f(x, y))).save(path).unwrap();
    }

    #[test]
    fn png_loads_as_rgba8_with_row_zero_at_the_top() {
        let dir = temp_dir("png");
        let path = dir.join("t.png");
        write_png(&path, 3, 2, |x, y| [x as u8 * 10, y as u8 * 100, 7, 255]);
        let t = load_texture(&path, ColorSpace::Srgb).unwrap();
        assert_eq!((t.width, t.height, t.layers, t.color_space), (3, 2, 1, ColorSpace::Srgb));
        assert_eq!(t.texel(2, 0), [20, 0, 7, 255]);
        assert_eq!(t.texel(1, 1), [10, 100, 7, 255], "row 1 is the second image row");
        let linear = load_texture(&path, ColorSpace::Linear).unwrap();
        assert_eq!((linear.color_space, linear.rgba8), (ColorSpace::Linear, t.rgba8));
    }

    #[test]
    fn grey_png_expands_to_opaque_rgba() {
        let dir = temp_dir("grey");
        let path = dir.join("g.png");
        image::GrayImage::from_fn(2, 2, |x, _| image::Luma([x as u8 * 200])).save(&path).unwrap();
        let t = load_texture(&path, ColorSpace::Linear).unwrap();
        assert_eq!(t.texel(1, 0), [200, 200, 200, 255]);
    }

    #[test]
    fn sixteen_bit_data_keeps_its_precision() {
        let path = temp_dir("sixteen").join("n16.png");
        let img = image::ImageBuffer::<image::Rgb<u16>, _>::from_fn(3, 1, |x, _| {
            image::Rgb([x as u16 * 20000 + 1, 32768, 65535])
        });
        img.save(&path).unwrap();
        let t = load_texture(&path, ColorSpace::Linear).unwrap();
        assert_eq!(t.color_space, ColorSpace::Float);
        // Held as 16-bit UNORM on the GPU: 8 bytes a texel, half of RGBA32F's.
        assert!(t.unorm16);
        assert_eq!(t.gpu_bytes_per_texel(crate::scene::SrgbStorage::Srgb8), 8);
        for x in 0..3 {
            assert_eq!((t.rgba32f[4 * x] as f64 * 65535.0).round() as u32, x as u32 * 20000 + 1);
            assert!((t.rgba32f[4 * x + 1] as f64 - 32768.0 / 65535.0).abs() < 1e-7);
            assert_eq!(t.rgba32f[4 * x + 3], 1.0);
        }
        // The words the GPU image is given are the file's.
        let mut words = vec![0u8; t.rgba32f.len() * 2];
        crate::scene::storage::f32_to_unorm16(bytemuck::cast_slice(&t.rgba32f), &mut words);
        let first: Vec<u16> = words.chunks_exact(2).take(4).map(|w| u16::from_le_bytes([w[0], w[1]])).collect();
        assert_eq!(first, [1, 32768, 65535, 65535]);
        // An EXR or a PNG asked for as float may hold anything: RGBA32F.
        assert!(!load_texture(&path, ColorSpace::Float).unwrap().unorm16);
        // As colour it is sampled through an 8-bit sRGB format.
        assert_eq!(load_texture(&path, ColorSpace::Srgb).unwrap().color_space, ColorSpace::Srgb);
    }

    #[test]
    fn jpeg_loads() {
        let dir = temp_dir("jpeg");
        let path = dir.join("t.jpg");
        image::RgbImage::from_pixel(8, 8, image::Rgb([200, 100, 50])).save(&path).unwrap();
        let t = load_texture(&path, ColorSpace::Srgb).unwrap();
        let [r, g, b, a] = t.texel(4, 4);
        assert!(r.abs_diff(200) < 4 && g.abs_diff(100) < 4 && b.abs_diff(50) < 4 && a == 255, "{:?}", t.texel(4, 4));
    }

    #[test]
    fn exr_loads_as_float_whatever_was_asked() {
        let dir = temp_dir("exr");
        let path = dir.join("hdr.exr");
        image::Rgba32FImage::from_fn(2, 1, |x, _| image::Rgba([4.0 * x as f32, 0.5, 0.25, 1.0])).save(&path).unwrap();
        let t = load_texture(&path, ColorSpace::Srgb).unwrap();
        assert_eq!(t.color_space, ColorSpace::Float);
        assert!(t.rgba8.is_empty());
        assert_eq!(&t.rgba32f[4..8], &[4.0, 0.5, 0.25, 1.0], "values above 1 survive");
    }

    #[test]
    fn png_asked_for_as_float_is_linear_data() {
        let dir = temp_dir("png-float");
        let path = dir.join("t.png");
        write_png(&path, 1, 1, |_, _| [255, 51, 0, 255]);
        let t = load_texture(&path, ColorSpace::Float).unwrap();
        assert_eq!(t.color_space, ColorSpace::Float);
        assert!((t.rgba32f[1] - 0.2).abs() < 1e-6);
    }

    #[test]
    fn missing_file_error_names_it() {
        let path = temp_dir("missing").join("nope.png");
        let msg = load_texture(&path, ColorSpace::Srgb).unwrap_err().to_string();
        assert!(msg.contains("nope.png") && msg.contains("cannot open texture"), "{msg}");
    }

    #[test]
    fn corrupt_file_error_names_it() {
        let dir = temp_dir("corrupt");
        let path = dir.join("broken.png");
        std::fs::write(&path, b"\x89PNG\r\n\x1a\nthis is not really a png").unwrap();
        let msg = load_texture(&path, ColorSpace::Srgb).unwrap_err().to_string();
        assert!(msg.contains("broken.png") && msg.contains("cannot decode"), "{msg}");
    }

    /// The colour that identifies face `i` in the cube tests.
    fn face_color(i: usize) -> [u8; 4] {
        [i as u8 * 40, 255 - i as u8 * 40, 9, 255]
    }

    #[test]
    fn six_faces_load_in_order() {
        let dir = temp_dir("six");
        let paths: [PathBuf; 6] = std::array::from_fn(|i| dir.join(format!("f{i}.png")));
        for (i, p) in paths.iter().enumerate() {
            write_png(p, 4, 4, |_, _| face_color(i));
        }
        let cube = load_cube(&paths, ColorSpace::Srgb).unwrap();
        assert_eq!((cube.width, cube.layers), (4, 6));
        for i in 0..6 {
            assert_eq!(&cube.rgba8[i * 64..i * 64 + 4], &face_color(i));
        }
    }

    #[test]
    fn cube_face_of_another_size_is_named() {
        let dir = temp_dir("six-bad");
        let paths: [PathBuf; 6] = std::array::from_fn(|i| dir.join(format!("f{i}.png")));
        for (i, p) in paths.iter().enumerate() {
            let size = if i == 3 { 2 } else { 4 };
            write_png(p, size, size, |_, _| face_color(i));
        }
        let msg = load_cube(&paths, ColorSpace::Srgb).unwrap_err().to_string();
        assert!(msg.contains("f3.png") && msg.contains("-Y"), "{msg}");
    }

    /// Writes a cross image with cells from `cells`; each face's cell is its colour with the
    /// texel at the cell's top-left corner marked white, to check orientation.
    fn write_cross(path: &Path, cols: u32, rows: u32, cells: &[Cell; 6]) {
        let n = 4;
        write_png(path, cols * n, rows * n, |x, y| {
            let (c, r) = (x / n, y / n);
            match cells.iter().position(|&(cc, cr, _)| (cc, cr) == (c, r)) {
                Some(_) if x % n == 0 && y % n == 0 => [255, 255, 255, 255],
                Some(i) => face_color(i),
                None => [0, 0, 0, 0],
            }
        });
    }

    #[test]
    fn horizontal_cross_splits_into_faces() {
        let dir = temp_dir("hcross");
        let path = dir.join("cross.png");
        write_cross(&path, 4, 3, &HORIZONTAL);
        let cube = load_cube_cross(&path, ColorSpace::Srgb).unwrap();
        assert_eq!((cube.width, cube.height, cube.layers), (4, 4, 6));
        for (i, name) in FACE_NAMES.iter().enumerate() {
            let face = &cube.rgba8[i * 64..(i + 1) * 64];
            assert_eq!(&face[0..4], &[255; 4], "face {name}: top-left marker stays top-left");
            assert_eq!(&face[4..8], &face_color(i), "face {name} came from the wrong cell");
        }
    }

    #[test]
    fn vertical_cross_rotates_the_bottom_face() {
        let dir = temp_dir("vcross");
        let path = dir.join("cross.png");
        write_cross(&path, 3, 4, &VERTICAL);
        let cube = load_cube_cross(&path, ColorSpace::Srgb).unwrap();
        for (i, name) in FACE_NAMES.iter().enumerate() {
            let face = &cube.rgba8[i * 64..(i + 1) * 64];
            let marker = if i == 5 { 15 } else { 0 };
            assert_eq!(&face[marker * 4..marker * 4 + 4], &[255; 4], "face {name}");
            assert_eq!(&face[32..36], &face_color(i), "face {name} came from the wrong cell");
        }
    }

    #[test]
    fn cross_of_wrong_aspect_is_an_error() {
        let dir = temp_dir("badcross");
        let path = dir.join("cross.png");
        write_png(&path, 10, 10, |_, _| [0; 4]);
        let msg = load_cube_cross(&path, ColorSpace::Srgb).unwrap_err().to_string();
        assert!(msg.contains("cross.png") && msg.contains("10x10"), "{msg}");
    }

    #[test]
    fn checker_is_magenta_and_black() {
        let t = checker("x.png", ColorSpace::Srgb);
        assert_eq!((t.width, t.height, t.rgba8.len()), (8, 8, 256));
        assert_eq!(
            (t.texel(0, 0), t.texel(1, 0), t.texel(1, 1)),
            ([255, 0, 255, 255], [0, 0, 0, 255], [255, 0, 255, 255])
        );
        let f = checker("x.exr", ColorSpace::Float);
        assert_eq!((f.rgba32f.len(), f.rgba8.len()), (256, 0));
        assert_eq!(checker_cube("env", ColorSpace::Srgb).unwrap().layers, 6);
    }
}
