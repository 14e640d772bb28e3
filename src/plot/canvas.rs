//! A small SVG writer: the elements the figures use, with coordinates written to a hundredth
//! of a pixel (so paths are drawn anti-aliased, not rounded to whole pixels) and text escaped.

use std::fmt::Write;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Colour(pub u8, pub u8, pub u8);

impl Colour {
    /// The colour mixed towards black by `amount` in `[0, 1]`.
    pub fn darker(self, amount: f64) -> Colour {
        let f = |c: u8| (c as f64 * (1.0 - amount)).round() as u8;
        Colour(f(self.0), f(self.1), f(self.2))
    }
}

impl std::fmt::Display for Colour {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// How an element is painted: an optional fill, an optional stroke, and its opacity.
#[derive(Debug, Clone, Copy)]
pub struct Paint {
    pub fill: Option<Colour>,
    pub stroke: Option<(Colour, f64)>,
    pub opacity: f64,
    pub dashed: bool,
}

impl Paint {
    /// A line of `colour` and `width` pixels.
    pub fn line(colour: Colour, width: f64) -> Paint {
        Paint { fill: None, stroke: Some((colour, width)), opacity: 1.0, dashed: false }
    }

    /// A shape filled with `colour`.
    pub fn filled(colour: Colour) -> Paint {
        Paint { fill: Some(colour), stroke: None, opacity: 1.0, dashed: false }
    }

    /// The same paint at `opacity`.
    pub fn opacity(self, opacity: f64) -> Paint {
        Paint { opacity, ..self }
    }

    /// The same paint with an outline of `colour` and `width`.
    pub fn outlined(self, colour: Colour, width: f64) -> Paint {
        Paint { stroke: Some((colour, width)), ..self }
    }

    /// The same paint with a dashed stroke.
    pub fn dashed(self) -> Paint {
        Paint { dashed: true, ..self }
    }

    fn attributes(&self) -> String {
        self.attributes_with(" opacity")
    }

    /// The attributes of a group of elements each painted so: the opacity as fill and stroke
    /// opacities, which apply to each element (a group's `opacity` would flatten its overlaps).
    fn group_attributes(&self) -> String {
        let mut a = self.attributes_with(" fill-opacity");
        if self.opacity < 1.0 && self.stroke.is_some() {
            write!(a, " stroke-opacity=\"{}\"", number(self.opacity)).unwrap();
        }
        a
    }

    fn attributes_with(&self, opacity: &str) -> String {
        let mut a = format!(" fill=\"{}\"", self.fill.map_or("none".to_string(), |c| c.to_string()));
        if let Some((colour, width)) = self.stroke {
            write!(a, " stroke=\"{colour}\" stroke-width=\"{}\"", number(width)).unwrap();
            a.push_str(" stroke-linejoin=\"round\" stroke-linecap=\"round\"");
        }
        if self.dashed {
            a.push_str(" stroke-dasharray=\"5 4\"");
        }
        if self.opacity < 1.0 {
            write!(a, "{opacity}=\"{}\"", number(self.opacity)).unwrap();
        }
        a
    }
}

/// Where a text is anchored horizontally.
#[derive(Debug, Clone, Copy)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

/// An SVG document being written.
pub struct Canvas {
    text: String,
    clips: usize,
    /// The ids of the shapes defined so far ([`Canvas::shapes`]).
    defined: Vec<String>,
}

impl Canvas {
    /// A white canvas `width × height` pixels.
    pub fn new(width: f64, height: f64) -> Canvas {
        let mut text = String::new();
        let (w, h) = (number(width), number(height));
        writeln!(
            text,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
             font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">"
        )
        .unwrap();
        writeln!(text, "<rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>").unwrap();
        Canvas { text, clips: 0, defined: Vec::new() }
    }

    /// Starts a group clipped to the rectangle `(x, y, width, height)`; close it with [`Canvas::end_group`].
    pub fn begin_clip(&mut self, x: f64, y: f64, width: f64, height: f64) {
        self.clips += 1;
        let id = self.clips;
        writeln!(
            self.text,
            "<clipPath id=\"clip{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath><g clip-path=\"url(#clip{id})\">",
            number(x),
            number(y),
            number(width),
            number(height)
        )
        .unwrap();
    }

    /// Ends the group begun last.
    pub fn end_group(&mut self) {
        self.text.push_str("</g>\n");
    }

    /// An open polyline through `points`.
    pub fn polyline(&mut self, points: &[(f64, f64)], paint: Paint) {
        if points.len() >= 2 {
            writeln!(self.text, "<polyline points=\"{}\"{}/>", point_list(points), paint.attributes()).unwrap();
        }
    }

    /// A closed polygon through `points`.
    pub fn polygon(&mut self, points: &[(f64, f64)], paint: Paint) {
        if points.len() >= 3 {
            writeln!(self.text, "<polygon points=\"{}\"{}/>", point_list(points), paint.attributes()).unwrap();
        }
    }

    /// A circle of `radius` pixels at `centre`.
    pub fn circle(&mut self, centre: (f64, f64), radius: f64, paint: Paint) {
        writeln!(
            self.text,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"{}/>",
            number(centre.0),
            number(centre.1),
            number(radius),
            paint.attributes()
        )
        .unwrap();
    }

    /// Circles of `radius` pixels at `centres`, all painted alike: one group, the paint written
    /// once (a swarm's thousands of markers).
    pub fn circles(&mut self, centres: &[(f64, f64)], radius: f64, paint: Paint) {
        if centres.is_empty() {
            return;
        }
        writeln!(self.text, "<g{}>", paint.group_attributes()).unwrap();
        let r = number(radius);
        for c in centres {
            writeln!(self.text, "<circle cx=\"{}\" cy=\"{}\" r=\"{r}\"/>", number(c.0), number(c.1)).unwrap();
        }
        self.text.push_str("</g>\n");
    }

    /// Copies of the closed polygon `shape` (points about the origin) at `centres`, all painted
    /// alike: the shape defined once (its first use names it `id`), each copy a `<use>`.
    pub fn shapes(&mut self, id: &str, shape: &[(f64, f64)], centres: &[(f64, f64)], paint: Paint) {
        if centres.is_empty() || shape.len() < 3 {
            return;
        }
        if !self.defined.iter().any(|d| d == id) {
            writeln!(self.text, "<defs><polygon id=\"{id}\" points=\"{}\"/></defs>", point_list(shape)).unwrap();
            self.defined.push(id.to_string());
        }
        writeln!(self.text, "<g{}>", paint.group_attributes()).unwrap();
        for c in centres {
            writeln!(self.text, "<use href=\"#{id}\" x=\"{}\" y=\"{}\"/>", number(c.0), number(c.1)).unwrap();
        }
        self.text.push_str("</g>\n");
    }

    /// A line of text at `at` (its baseline), `size` pixels high, optionally rotated by
    /// `degrees` about `at`.
    pub fn text(&mut self, at: (f64, f64), size: f64, anchor: Anchor, degrees: f64, content: &str) {
        self.text_with(at, size, anchor, degrees, content, "");
    }

    /// Horizontal text with a white halo, legible over bars and lines.
    pub fn text_on_white(&mut self, at: (f64, f64), size: f64, anchor: Anchor, content: &str) {
        let halo = " stroke=\"#ffffff\" stroke-width=\"3\" stroke-linejoin=\"round\" paint-order=\"stroke\"";
        self.text_with(at, size, anchor, 0.0, content, halo);
    }

    fn text_with(&mut self, at: (f64, f64), size: f64, anchor: Anchor, degrees: f64, content: &str, extra: &str) {
        let anchor = match anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let (x, y) = (number(at.0), number(at.1));
        let rotate =
            if degrees != 0.0 { format!(" transform=\"rotate({} {x} {y})\"", number(degrees)) } else { String::new() };
        writeln!(
            self.text,
            "<text x=\"{x}\" y=\"{y}\" font-size=\"{}\" text-anchor=\"{anchor}\" fill=\"#222222\"{rotate}{extra}>{}</text>",
            number(size),
            escape(content)
        )
        .unwrap();
    }

    /// The finished document.
    pub fn finish(mut self) -> String {
        self.text.push_str("</svg>\n");
        self.text
    }
}

/// `v` to a hundredth, without trailing zeros and never as "-0".
pub fn number(v: f64) -> String {
    let mut s = format!("{:.2}", v);
    if s.contains('.') {
        s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    if s == "-0" {
        "0".to_string()
    } else {
        s
    }
}

fn point_list(points: &[(f64, f64)]) -> String {
    let mut s = String::with_capacity(points.len() * 14);
    for (k, p) in points.iter().enumerate() {
        if k > 0 {
            s.push(' ');
        }
        write!(s, "{},{}", number(p.0), number(p.1)).unwrap();
    }
    s
}

/// `text` as XML and HTML character data.
pub(crate) fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_hundredths_and_never_read_minus_zero() {
        assert_eq!(number(12.345), "12.35");
        assert_eq!(number(12.5), "12.5");
        assert_eq!(number(3.0), "3");
        assert_eq!(number(-0.001), "0");
        assert_eq!(number(-1.25), "-1.25");
    }
}
