//! How a figure becomes its files: a PNG is the figure's own SVG
//! rasterised by resvg (with the `pdf` feature, which brings usvg and
//! resvg; plotters' bitmap backend without it), an SVG is plotters' SVG
//! sized in points, a PDF is that SVG converted by svg2pdf; a map's cells
//! are one raster image in each ([`Canvas`]), and without titles a
//! figure's title goes to a caption file beside it.

use std::path::{Path, PathBuf};

use base64::Engine;
use plotters::prelude::*;

use super::figure::{
    Drawn, DrawnExt, Figure, FigureStyle, Format, Pt, Size, PNG_DPI, SVG_UNITS_PER_PT,
};
use super::plot::{create_plot_directory, draw_error, register_font, write_whole};
use super::OutputError;

/// A raster image over a rectangle of the figure: the cells of a map.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    /// Left, top, right, bottom, device units of the drawing.
    pub rect: (f64, f64, f64, f64),
    pub width: u32,
    pub height: u32,
    /// rgb8, row by row from the top.
    pub rgb: Vec<u8>,
}

impl Raster {
    /// The pixel of the image under device point (x, y), if any (nearest
    /// neighbour: each pixel of the image is a cell of the map).
    #[cfg(feature = "pdf")]
    fn at(&self, x: f64, y: f64) -> Option<[u8; 3]> {
        let (x0, y0, x1, y1) = self.rect;
        if x < x0 || x >= x1 || y < y0 || y >= y1 {
            return None;
        }
        let col = (((x - x0) / (x1 - x0)) * self.width as f64) as usize;
        let row = (((y - y0) / (y1 - y0)) * self.height as f64) as usize;
        let i = 3
            * (row.min(self.height as usize - 1) * self.width as usize
                + col.min(self.width as usize - 1));
        Some([self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }
}

/// What a figure is drawn onto beyond its backend: where its map cells go
/// — collected as [`Raster`]s, which every file format places as one image
/// under the rest of the drawing (one `<image>` in an SVG, one image
/// XObject in a PDF, painted into the PNG's pixels before the drawing is
/// rasterised over them), or (`inline`) drawn on the backend as rectangles
/// — and whether its title is drawn (`--no-title` leaves it to the
/// caption file).
#[derive(Debug)]
pub struct Canvas {
    rasters: Option<std::cell::RefCell<Vec<Raster>>>,
    titled: bool,
}

impl Canvas {
    /// Cells collected as images.
    pub fn collect(titled: bool) -> Canvas {
        Canvas {
            rasters: Some(Default::default()),
            titled,
        }
    }

    /// Cells drawn as rectangles.
    pub fn inline(titled: bool) -> Canvas {
        Canvas {
            rasters: None,
            titled,
        }
    }

    /// Whether the figure's title is drawn.
    pub fn titled(&self) -> bool {
        self.titled
    }

    /// The title to draw: `text`, or nothing without titles.
    pub fn title<'t>(&self, text: &'t str) -> &'t str {
        if self.titled {
            text
        } else {
            ""
        }
    }

    /// Takes `raster` if images are collected; else gives it back to be
    /// drawn inline.
    pub fn place(&self, raster: Raster) -> Option<Raster> {
        match &self.rasters {
            Some(collected) => {
                collected.borrow_mut().push(raster);
                None
            }
            None => Some(raster),
        }
    }

    fn into_rasters(self) -> Vec<Raster> {
        self.rasters.map(|c| c.into_inner()).unwrap_or_default()
    }
}

/// Writes `figure` as `dir/name.<ext>` in every format of `style`, each file
/// whole or not at all ([`write_whole`]); without titles
/// ([`FigureStyle::titles`] false) its title goes to `dir/name.caption.txt`
/// instead. Returns the files written.
pub fn render(
    dir: &Path,
    name: &str,
    style: &FigureStyle,
    figure: &impl Figure,
) -> Result<Vec<PathBuf>, OutputError> {
    if style.stop.as_ref().is_some_and(|s| s.is_requested()) {
        return Err(OutputError::Stopped);
    }
    create_plot_directory(dir)?;
    register_font();
    let width_pt = style.size.width_in() * 72.0;
    let height_pt = (width_pt * figure.aspect(style.size)).round();
    let size_pt = (width_pt, height_pt);
    let titled = style.titles;
    let mut written = Vec::new();
    for &format in &style.formats {
        let path = dir.join(format!("{name}.{}", format.extension()));
        let bytes = match format {
            Format::Png => png_bytes(figure, size_pt, titled),
            Format::Svg => svg_bytes(figure, size_pt, titled),
            Format::Pdf => pdf_bytes(figure, size_pt, titled),
        }
        .map_err(|message| draw_error(&path, &message))?;
        write_whole(&path, |file| std::io::Write::write_all(file, &bytes))?;
        written.push(path);
    }
    if !titled {
        let path = dir.join(format!("{name}.caption.txt"));
        super::plot::write_text(&path, &format!("{}\n", figure.title()))?;
        written.push(path);
    }
    Ok(written)
}

/// The figure drawn as its PNG is, at `size`: (width, height, rgb8
/// pixels, row by row from the top). Tests count the pixels of a colour
/// with it (every legend entry visible).
pub fn raster(figure: &impl Figure, size: Size) -> Drawn<(u32, u32, Vec<u8>)> {
    register_font();
    let width_pt = size.width_in() * 72.0;
    let height_pt = (width_pt * figure.aspect(size)).round();
    raster_pt(figure, (width_pt, height_pt), true)
}

/// The figure's SVG at `size` (titled) and its maps' cells: what tests read
/// of a vector file.
pub fn svg_of(figure: &impl Figure, size: Size) -> Drawn<(String, Vec<Raster>)> {
    register_font();
    let width_pt = size.width_in() * 72.0;
    let height_pt = (width_pt * figure.aspect(size)).round();
    let (_, rasters) = svg_layers(figure, (width_pt, height_pt), (true, true))?;
    let text = String::from_utf8(svg_bytes(figure, (width_pt, height_pt), true)?)
        .map_err(|e| e.to_string())?;
    Ok((text, rasters))
}

/// The PNG's pixels: the figure's own SVG rasterised by resvg (strokes
/// keep their width and dashes at any angle, edges anti-aliased, the text
/// set by usvg in the embedded font), over its maps' cells painted first.
#[cfg(feature = "pdf")]
fn raster_pt(
    figure: &impl Figure,
    size_pt: (f64, f64),
    titled: bool,
) -> Drawn<(u32, u32, Vec<u8>)> {
    use resvg::tiny_skia;
    let pt = Pt(PNG_DPI / 72.0);
    let (width, height) = (pt.u(size_pt.0), pt.u(size_pt.1));
    let (svg, rasters) = svg_layers(figure, size_pt, (false, titled))?;
    let tree = usvg_tree(&svg)?;
    let mut pixmap = tiny_skia::Pixmap::new(width, height).ok_or("an empty figure")?;
    pixmap.fill(tiny_skia::Color::WHITE);
    // Device units of the SVG per PNG pixel.
    let per_pixel = SVG_UNITS_PER_PT / pt.0;
    for raster in &rasters {
        let data = pixmap.data_mut();
        for row in 0..height as usize {
            for col in 0..width as usize {
                let (x, y) = (
                    (col as f64 + 0.5) * per_pixel,
                    (row as f64 + 0.5) * per_pixel,
                );
                if let Some([r, g, b]) = raster.at(x, y) {
                    let i = 4 * (row * width as usize + col);
                    data[i..i + 4].copy_from_slice(&[r, g, b, 255]);
                }
            }
        }
    }
    // usvg sizes the tree from the SVG's points at its own dpi.
    let scale = width as f32 / tree.size().width();
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    // Opaque everywhere (white beneath): premultiplied rgba is rgb.
    let rgb = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    Ok((width, height, rgb))
}

/// Without the `pdf` feature (no usvg/resvg): plotters' bitmap backend.
#[cfg(not(feature = "pdf"))]
fn raster_pt(
    figure: &impl Figure,
    (width_pt, height_pt): (f64, f64),
    titled: bool,
) -> Drawn<(u32, u32, Vec<u8>)> {
    let pt = Pt(PNG_DPI / 72.0);
    let (width, height) = (pt.u(width_pt), pt.u(height_pt));
    let mut pixels = vec![0u8; 3 * width as usize * height as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        root.fill(&WHITE).drawn()?;
        figure.draw(&root, pt, &Canvas::inline(titled))?;
        root.present().drawn()?;
    }
    Ok((width, height, pixels))
}

fn png_bytes(figure: &impl Figure, size_pt: (f64, f64), titled: bool) -> Drawn<Vec<u8>> {
    let (width, height, pixels) = raster_pt(figure, size_pt, titled)?;
    encode_png(&pixels, width, height)
}

fn encode_png(rgb: &[u8], width: u32, height: u32) -> Drawn<Vec<u8>> {
    let mut png = Vec::new();
    image::ImageEncoder::write_image(
        image::codecs::png::PngEncoder::new(&mut png),
        rgb,
        width,
        height,
        image::ColorType::Rgb8,
    )
    .drawn()?;
    Ok(png)
}

/// The figure as an SVG sized in points (white beneath it where
/// `background`) without its maps' cells, and those cells.
fn svg_layers(
    figure: &impl Figure,
    (width_pt, height_pt): (f64, f64),
    (background, titled): (bool, bool),
) -> Drawn<(String, Vec<Raster>)> {
    let pt = Pt(SVG_UNITS_PER_PT);
    let (width, height) = (pt.u(width_pt), pt.u(height_pt));
    let mut text = String::new();
    let images = Canvas::collect(titled);
    {
        let root = SVGBackend::with_string(&mut text, (width, height)).into_drawing_area();
        if background {
            root.fill(&WHITE).drawn()?;
        }
        figure.draw(&root, pt, &images)?;
        root.present().drawn()?;
    }
    // The user units stay those of the viewBox; the printed size is in points.
    let units = format!("width=\"{width}\" height=\"{height}\"");
    let printed = format!("width=\"{width_pt}pt\" height=\"{height_pt}pt\"");
    Ok((text.replacen(&units, &printed, 1), images.into_rasters()))
}

/// The SVG file: the drawing with each map as one embedded PNG
/// (`<image>`, drawn without smoothing so that each pixel is a cell) on the
/// white beneath everything else.
fn svg_bytes(figure: &impl Figure, size_pt: (f64, f64), titled: bool) -> Drawn<Vec<u8>> {
    let (mut text, rasters) = svg_layers(figure, size_pt, (true, titled))?;
    if !rasters.is_empty() {
        let mut images = String::new();
        for raster in &rasters {
            let png = encode_png(&raster.rgb, raster.width, raster.height)?;
            let (x0, y0, x1, y1) = raster.rect;
            images.push_str(&format!(
                "\n<image x=\"{x0}\" y=\"{y0}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" image-rendering=\"optimizeSpeed\" style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{}\"/>",
                x1 - x0,
                y1 - y0,
                base64::engine::general_purpose::STANDARD.encode(&png)
            ));
        }
        // After the white background, the first element of the drawing.
        let background = text
            .find("<rect")
            .and_then(|at| text[at..].find("/>").map(|end| at + end + 2))
            .ok_or("an SVG without its background")?;
        text.insert_str(background, &images);
    }
    Ok(text.into_bytes())
}

/// `svg` read by usvg with the embedded DejaVu Sans as its only font (no
/// system font is looked up, so a machine without fonts draws the same).
#[cfg(feature = "pdf")]
fn usvg_tree(svg: &str) -> Drawn<svg2pdf::usvg::Tree> {
    use super::plot::{FONT_BYTES, FONT_FAMILY};
    let mut options = svg2pdf::usvg::Options {
        font_family: FONT_FAMILY.to_string(),
        ..svg2pdf::usvg::Options::default()
    };
    let fonts = options.fontdb_mut();
    fonts.load_font_data(FONT_BYTES.to_vec());
    fonts.set_sans_serif_family(FONT_FAMILY);
    svg2pdf::usvg::Tree::from_data(svg.as_bytes(), &options).drawn()
}

/// The figure's SVG as a one-page PDF (svg2pdf): paths stay paths, text
/// stays text in the embedded DejaVu Sans (the font the PNGs are drawn
/// with), the page `width_pt` × `height_pt`; each map one image XObject
/// (Flate, not interpolated) under the drawing.
#[cfg(feature = "pdf")]
fn pdf_bytes(figure: &impl Figure, size_pt: (f64, f64), titled: bool) -> Drawn<Vec<u8>> {
    let (svg, rasters) = svg_layers(figure, size_pt, (true, titled))?;
    if rasters.is_empty() {
        let tree = usvg_tree(&svg)?;
        // usvg reads the SVG's points at its own dpi; the page keeps them points.
        let page = svg2pdf::PageOptions {
            dpi: svg2pdf::usvg::Options::default().dpi,
        };
        return svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page).drawn();
    }
    // The drawing without its white, over the maps.
    let (svg, rasters) = svg_layers(figure, size_pt, (false, titled))?;
    pdf_with_images(&usvg_tree(&svg)?, &rasters, size_pt)
}

/// A page of `size_pt` with white beneath, the `rasters` on it and the
/// drawing (`tree`, as svg2pdf's XObject) over them.
#[cfg(feature = "pdf")]
fn pdf_with_images(
    tree: &svg2pdf::usvg::Tree,
    rasters: &[Raster],
    (width_pt, height_pt): (f64, f64),
) -> Drawn<Vec<u8>> {
    use pdf_writer::{Content, Filter, Finish, Name, Pdf, Rect, Ref, TextStr};
    let (chunk, drawing) = svg2pdf::to_chunk(tree, svg2pdf::ConversionOptions::default())
        .map_err(|e| e.to_string())?;
    let mut next = Ref::new(1);
    let catalog = next.bump();
    let pages = next.bump();
    let page = next.bump();
    let content_id = next.bump();
    let info = next.bump();
    let image_ids: Vec<Ref> = rasters.iter().map(|_| next.bump()).collect();
    let mut map = std::collections::HashMap::new();
    let chunk = chunk.renumber(|old| *map.entry(old).or_insert_with(|| next.bump()));
    let drawing = map[&drawing];
    let mut pdf = Pdf::new();
    pdf.catalog(catalog).pages(pages);
    pdf.pages(pages).kids([page]).count(1);
    let units = 1.0 / SVG_UNITS_PER_PT;
    let mut content = Content::new();
    content.set_fill_rgb(1.0, 1.0, 1.0);
    content.rect(0.0, 0.0, width_pt as f32, height_pt as f32);
    content.fill_nonzero();
    let names: Vec<String> = (0..rasters.len()).map(|i| format!("Im{i}")).collect();
    for (raster, name) in rasters.iter().zip(&names) {
        let (x0, y0, x1, y1) = raster.rect;
        let (w, h) = ((x1 - x0) * units, (y1 - y0) * units);
        content.save_state();
        content.transform([
            w as f32,
            0.0,
            0.0,
            h as f32,
            (x0 * units) as f32,
            (height_pt - y1 * units) as f32,
        ]);
        content.x_object(Name(name.as_bytes()));
        content.restore_state();
    }
    content.save_state();
    content.transform([width_pt as f32, 0.0, 0.0, height_pt as f32, 0.0, 0.0]);
    content.x_object(Name(b"Drawing"));
    content.restore_state();
    let stream = miniz_oxide::deflate::compress_to_vec_zlib(&content.finish(), 6);
    pdf.stream(content_id, &stream).filter(Filter::FlateDecode);
    for (raster, &id) in rasters.iter().zip(&image_ids) {
        let data = miniz_oxide::deflate::compress_to_vec_zlib(&raster.rgb, 6);
        let mut image = pdf.image_xobject(id, &data);
        image.filter(Filter::FlateDecode);
        image.width(raster.width as i32);
        image.height(raster.height as i32);
        image.color_space().device_rgb();
        image.bits_per_component(8);
        image.interpolate(false);
        image.finish();
    }
    let mut page_writer = pdf.page(page);
    page_writer.media_box(Rect::new(0.0, 0.0, width_pt as f32, height_pt as f32));
    page_writer.parent(pages);
    page_writer.contents(content_id);
    let mut resources = page_writer.resources();
    let mut objects = resources.x_objects();
    for (name, &id) in names.iter().zip(&image_ids) {
        objects.pair(Name(name.as_bytes()), id);
    }
    objects.pair(Name(b"Drawing"), drawing);
    objects.finish();
    resources.finish();
    page_writer.finish();
    pdf.extend(&chunk);
    pdf.document_info(info)
        .producer(TextStr("gearsweep (svg2pdf, pdf-writer)"));
    Ok(pdf.finish())
}

/// A build without the `pdf` feature draws no PDF.
#[cfg(not(feature = "pdf"))]
fn pdf_bytes(_figure: &impl Figure, _size_pt: (f64, f64), _titled: bool) -> Drawn<Vec<u8>> {
    Err("this build writes no PDF (it was built without the `pdf` feature); use --format png or svg".to_string())
}
