#include "report_canvas.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli.h"
#include "image_io.h"
#include "paths.h"

namespace report
{
namespace
{

// OpenCV draws on whole pixels; its shift argument gives sub-pixel positions.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;

cv::Point fixed(double x, double y)
{
    return {int(std::lround(x * kScale)), int(std::lround(y * kScale))};
}

cv::Scalar bgr(Colour c)
{
    return {double(c.b), double(c.g), double(c.r)};
}

int thickness(double line_width)
{
    return std::max(1, int(std::lround(line_width)));
}

class PngCanvas final : public Canvas
{
  public:
    PngCanvas(int w, int h) : picture_(h, w, CV_8UC3, cv::Scalar(255, 255, 255)), target_(picture_)
    {
    }
    int width() const override
    {
        return picture_.cols;
    }
    int height() const override
    {
        return picture_.rows;
    }
    void fill_rect(double x, double y, double w, double h, Colour fill) override
    {
        x -= ox_;
        y -= oy_;
        cv::rectangle(target_, fixed(x, y), fixed(x + w, y + h), bgr(fill), cv::FILLED, cv::LINE_8,
                      kShift);
    }
    void stroke_rect(double x, double y, double w, double h, Colour stroke,
                     double line_width) override
    {
        polyline({{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}}, stroke, line_width, true, 0);
    }
    void polyline(const std::vector<Point> &points, Colour stroke, double line_width, bool closed,
                  double dash) override
    {
        if (points.size() < 2)
            return;
        std::vector<Point> path = points;
        if (closed)
            path.push_back(points.front());
        if (dash <= 0) {
            std::vector<cv::Point> p;
            for (const Point &q : path)
                p.push_back(fixed(q.x - ox_, q.y - oy_));
            cv::polylines(target_, p, false, bgr(stroke), thickness(line_width), cv::LINE_AA,
                          kShift);
            return;
        }
        // Dashes along the path's length: on for `dash` pixels, off for as many.
        double along = 0;
        for (size_t i = 0; i + 1 < path.size(); i++) {
            const Point a = path[i], b = path[i + 1];
            const double len = std::hypot(b.x - a.x, b.y - a.y);
            double s = 0;
            while (s < len) {
                const double phase = std::fmod(along + s, 2 * dash);
                const double step = std::min(len - s, (phase < dash ? dash : 2 * dash) - phase);
                if (phase < dash) {
                    const double t0 = s / len, t1 = (s + step) / len;
                    cv::line(target_,
                             fixed(a.x + (b.x - a.x) * t0 - ox_, a.y + (b.y - a.y) * t0 - oy_),
                             fixed(a.x + (b.x - a.x) * t1 - ox_, a.y + (b.y - a.y) * t1 - oy_),
                             bgr(stroke), thickness(line_width), cv::LINE_AA, kShift);
                }
                s += std::max(step, 1e-9);
            }
            along += len;
        }
    }
    void fill_circle(double x, double y, double radius, Colour fill) override
    {
        cv::circle(target_, fixed(x - ox_, y - oy_), int(std::lround(radius * kScale)), bgr(fill),
                   cv::FILLED, cv::LINE_AA, kShift);
    }
    void text(double x, double y, const std::string &s, double size, Colour colour, Anchor anchor,
              bool bold) override
    {
        const int face = cv::FONT_HERSHEY_SIMPLEX;
        const int weight = bold ? std::max(2, int(size / 10)) : std::max(1, int(size / 16));
        // Hershey glyphs' capitals are about 0.7 of the font's height.
        const double font_scale =
            cv::getFontScaleFromHeight(face, int(std::lround(size * 0.7)), weight);
        int baseline = 0;
        const cv::Size extent = cv::getTextSize(s, face, font_scale, weight, &baseline);
        double left = x;
        if (anchor == Anchor::Middle)
            left -= extent.width / 2.0;
        else if (anchor == Anchor::End)
            left -= extent.width;
        cv::putText(target_, s, cv::Point(int(std::lround(left - ox_)), int(std::lround(y - oy_))),
                    face, font_scale, bgr(colour), weight, cv::LINE_AA);
    }
    void image(double x, double y, double w, double h, const cv::Mat &picture) override
    {
        const cv::Rect box(int(std::lround(x - ox_)), int(std::lround(y - oy_)),
                           std::max(1, int(std::lround(w))), std::max(1, int(std::lround(h))));
        const cv::Rect inside = box & cv::Rect(0, 0, target_.cols, target_.rows);
        if (inside.empty())
            return;
        cv::Mat scaled;
        cv::resize(picture, scaled, box.size(), 0, 0, cv::INTER_LINEAR);
        scaled(inside - box.tl()).copyTo(target_(inside));
    }
    void clip_begin(double x, double y, double w, double h) override
    {
        const cv::Rect box =
            cv::Rect(int(std::floor(x)), int(std::floor(y)), int(std::ceil(w)), int(std::ceil(h))) &
            cv::Rect(0, 0, picture_.cols, picture_.rows);
        target_ = picture_(box);
        ox_ = box.x;
        oy_ = box.y;
    }
    void clip_end() override
    {
        target_ = picture_;
        ox_ = oy_ = 0;
    }
    void save(const std::string &path) const override
    {
        // zlib's level 6: 10% smaller than OpenCV's default 3 at 1.5x its time; level 9
        // saves 3% more for 5.5x (measured on the README's report: 601, 541, 525 KB in
        // 0.09, 0.13, 0.73 s).
        std::vector<unsigned char> png;
        cv::imencode(".png", picture_, png, {cv::IMWRITE_PNG_COMPRESSION, 6});
        image_io::write_file(path, png.data(), png.size(), "the report");
    }

  private:
    cv::Mat picture_;
    cv::Mat target_; // the clip's region of picture_ (all of it without a clip)
    double ox_ = 0, oy_ = 0;
};

std::string hex(Colour c)
{
    char s[8];
    std::snprintf(s, sizeof s, "#%02x%02x%02x", c.r, c.g, c.b);
    return s;
}

std::string escaped(const std::string &s)
{
    std::string out;
    for (char c : s) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        default: out += c;
        }
    }
    return out;
}

std::string base64(const std::vector<unsigned char> &bytes)
{
    static const char kDigits[] =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const unsigned n = unsigned(bytes[i]) << 16 |
                           (i + 1 < bytes.size() ? unsigned(bytes[i + 1]) << 8 : 0u) |
                           (i + 2 < bytes.size() ? unsigned(bytes[i + 2]) : 0u);
        out += kDigits[n >> 18 & 63];
        out += kDigits[n >> 12 & 63];
        out += i + 1 < bytes.size() ? kDigits[n >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? kDigits[n & 63] : '=';
    }
    return out;
}

class SvgCanvas final : public Canvas
{
  public:
    SvgCanvas(int w, int h) : width_(w), height_(h)
    {
        body_.precision(6);
        fill_rect(0, 0, w, h, {255, 255, 255});
    }
    int width() const override
    {
        return width_;
    }
    int height() const override
    {
        return height_;
    }
    void fill_rect(double x, double y, double w, double h, Colour fill) override
    {
        body_ << "<rect x=\"" << x << "\" y=\"" << y << "\" width=\"" << w << "\" height=\"" << h
              << "\" fill=\"" << hex(fill) << "\"/>\n";
    }
    void stroke_rect(double x, double y, double w, double h, Colour stroke,
                     double line_width) override
    {
        body_ << "<rect x=\"" << x << "\" y=\"" << y << "\" width=\"" << w << "\" height=\"" << h
              << "\" fill=\"none\" stroke=\"" << hex(stroke) << "\" stroke-width=\"" << line_width
              << "\"/>\n";
    }
    void polyline(const std::vector<Point> &points, Colour stroke, double line_width, bool closed,
                  double dash) override
    {
        if (points.size() < 2)
            return;
        body_ << (closed ? "<polygon" : "<polyline") << " fill=\"none\" stroke=\"" << hex(stroke)
              << "\" stroke-width=\"" << line_width
              << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"";
        if (dash > 0)
            body_ << " stroke-dasharray=\"" << dash << "\"";
        body_ << " points=\"";
        for (const Point &p : points)
            body_ << p.x << ',' << p.y << ' ';
        body_ << "\"/>\n";
    }
    void fill_circle(double x, double y, double radius, Colour fill) override
    {
        body_ << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"" << radius << "\" fill=\""
              << hex(fill) << "\"/>\n";
    }
    void text(double x, double y, const std::string &s, double size, Colour colour, Anchor anchor,
              bool bold) override
    {
        body_ << "<text x=\"" << x << "\" y=\"" << y << "\" font-size=\"" << size * 0.85
              << "\" fill=\"" << hex(colour) << "\""
              << (anchor == Anchor::Middle ? " text-anchor=\"middle\""
                  : anchor == Anchor::End  ? " text-anchor=\"end\""
                                           : "")
              << (bold ? " font-weight=\"bold\"" : "") << ">" << escaped(s) << "</text>\n";
    }
    void image(double x, double y, double w, double h, const cv::Mat &picture) override
    {
        std::vector<unsigned char> png;
        cv::imencode(".png", picture, png);
        body_ << "<image x=\"" << x << "\" y=\"" << y << "\" width=\"" << w << "\" height=\"" << h
              << "\" preserveAspectRatio=\"none\" href=\"data:image/png;base64," << base64(png)
              << "\"/>\n";
    }
    void clip_begin(double x, double y, double w, double h) override
    {
        const int id = clips_++;
        body_ << "<clipPath id=\"clip" << id << "\"><rect x=\"" << x << "\" y=\"" << y
              << "\" width=\"" << w << "\" height=\"" << h << "\"/></clipPath>\n"
              << "<g clip-path=\"url(#clip" << id << ")\">\n";
    }
    void clip_end() override
    {
        body_ << "</g>\n";
    }
    void save(const std::string &path) const override
    {
        std::ostringstream doc;
        doc << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << width_
            << "\" height=\"" << height_ << "\" viewBox=\"0 0 " << width_ << ' ' << height_
            << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n"
            << body_.str() << "</svg>\n";
        const std::string text = doc.str();
        image_io::write_file(path, text.data(), text.size(), "the report");
    }

  private:
    int width_, height_;
    std::ostringstream body_;
    int clips_ = 0;
};

} // namespace

void Canvas::arrow(Point from, Point to, Colour stroke, double line_width, double head)
{
    const double dx = to.x - from.x, dy = to.y - from.y, len = std::hypot(dx, dy);
    if (len < 1e-9)
        return;
    polyline({from, to}, stroke, line_width);
    const double ux = dx / len, uy = dy / len, h = std::min(head, 0.6 * len);
    polyline({{to.x - h * (ux - 0.5 * uy), to.y - h * (uy + 0.5 * ux)},
              to,
              {to.x - h * (ux + 0.5 * uy), to.y - h * (uy - 0.5 * ux)}},
             stroke, line_width);
}

double Canvas::text_width(const std::string &s, double size)
{
    int baseline = 0;
    const double scale =
        cv::getFontScaleFromHeight(cv::FONT_HERSHEY_SIMPLEX, int(std::lround(size * 0.7)), 1);
    return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
}

bool is_report_path(const std::string &path)
{
    return has_extension(path, ".png") || has_extension(path, ".svg");
}

std::unique_ptr<Canvas> make_canvas(const std::string &path, int width, int height)
{
    if (has_extension(path, ".svg"))
        return std::make_unique<SvgCanvas>(width, height);
    if (has_extension(path, ".png"))
        return std::make_unique<PngCanvas>(width, height);
    throw cli::UsageError(path + ": expected a .png or .svg report");
}

const std::vector<Colour> &viridis()
{
    static const std::vector<Colour> table = [] {
        cv::Mat ramp(1, 256, CV_8UC1), coloured;
        for (int i = 0; i < 256; i++)
            ramp.at<uint8_t>(0, i) = uint8_t(i);
        cv::applyColorMap(ramp, coloured, cv::COLORMAP_VIRIDIS);
        std::vector<Colour> t(256);
        for (int i = 0; i < 256; i++) {
            const cv::Vec3b c = coloured.at<cv::Vec3b>(0, i);
            t[size_t(i)] = {c[2], c[1], c[0]};
        }
        return t;
    }();
    return table;
}

} // namespace report
