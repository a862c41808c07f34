// A drawing surface for the tool's reports (camproj inspect): one set of primitives drawn
// either into a PNG (OpenCV's anti-aliased drawing) or into an SVG document (vector, sharp
// at any zoom), so that a report's layout is written once for both. Coordinates are
// pixels of the picture, x to the right, y down; text is ASCII.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace report
{

struct Colour {
    uint8_t r, g, b;
};

struct Point {
    double x, y;
};

enum class Anchor { Start, Middle, End };

class Canvas
{
  public:
    virtual ~Canvas() = default;
    virtual int width() const = 0;
    virtual int height() const = 0;
    virtual void fill_rect(double x, double y, double w, double h, Colour fill) = 0;
    virtual void stroke_rect(double x, double y, double w, double h, Colour stroke,
                             double line_width) = 0;
    // A dashed line has dashes of `dash` pixels (0: solid).
    virtual void polyline(const std::vector<Point> &points, Colour stroke, double line_width,
                          bool closed = false, double dash = 0) = 0;
    virtual void fill_circle(double x, double y, double radius, Colour fill) = 0;
    // `size` is the font's height in pixels; (x, y) is the baseline's anchor point.
    virtual void text(double x, double y, const std::string &text, double size, Colour colour,
                      Anchor anchor = Anchor::Start, bool bold = false) = 0;
    // A raster picture (8-bit BGR) stretched over the rectangle.
    virtual void image(double x, double y, double w, double h, const cv::Mat &bgr) = 0;
    // Until clip_end(), nothing is drawn outside the rectangle. Clips do not nest.
    virtual void clip_begin(double x, double y, double w, double h) = 0;
    virtual void clip_end() = 0;
    // Writes the picture; throws cli::Failure naming the file when it cannot.
    virtual void save(const std::string &path) const = 0;

    // An arrow from `from` to `to` with a head of `head` pixels.
    void arrow(Point from, Point to, Colour stroke, double line_width, double head);
    // The width of `text` at `size` (an estimate for SVG, whose viewer picks the font).
    static double text_width(const std::string &text, double size);
};

// Whether `path` names a picture format make_canvas() writes (.png or .svg).
bool is_report_path(const std::string &path);

// A white canvas of `width` x `height` pixels for the format of `path`'s extension.
std::unique_ptr<Canvas> make_canvas(const std::string &path, int width, int height);

// 256 entries of the viridis colour map (dark blue to yellow): perceptually uniform,
// readable in grey and by colour-blind readers.
const std::vector<Colour> &viridis();

} // namespace report
