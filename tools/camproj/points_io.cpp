// Point files of `camproj project` (see points_io.h).
#include "points_io.h"

#include "paths.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace points_io
{
namespace
{

struct Line {
    const char *begin, *end;
};

// Splits [data, data + size) into lines, dropping a trailing '\r'.
class LineReader
{
  public:
    // `lines_before`: the lines above `data`, so that numbers count from the file's start.
    LineReader(const char *data, size_t size, unsigned long long lines_before = 0)
        : pos_(data), end_(data + size), number_(lines_before)
    {
    }
    bool next(Line &line)
    {
        if (pos_ >= end_)
            return false;
        const char *eol = static_cast<const char *>(std::memchr(pos_, '\n', size_t(end_ - pos_)));
        if (!eol)
            eol = end_;
        line.begin = pos_;
        line.end = eol;
        if (line.end > line.begin && line.end[-1] == '\r')
            line.end--;
        pos_ = eol < end_ ? eol + 1 : end_;
        number_++;
        return true;
    }
    unsigned long long number() const
    {
        return number_;
    }
    const char *position() const
    {
        return pos_;
    }

  private:
    const char *pos_, *end_;
    unsigned long long number_;
};

bool is_separator(char c, bool commas)
{
    return c == ' ' || c == '\t' || (commas && c == ',');
}

// Splits a line into at most `max` tokens (NUL-terminated copies of up to 63 characters).
size_t tokens(const Line &line, bool commas, char (*out)[64], size_t max, bool &too_long)
{
    size_t n = 0;
    too_long = false;
    const char *p = line.begin;
    while (p < line.end && n < max) {
        while (p < line.end && is_separator(*p, commas))
            p++;
        if (p >= line.end)
            break;
        const char *start = p;
        while (p < line.end && !is_separator(*p, commas))
            p++;
        size_t length = size_t(p - start);
        if (length >= 64) {
            too_long = true;
            return n;
        }
        std::memcpy(out[n], start, length);
        out[n][length] = '\0';
        n++;
    }
    return n;
}

// How many separated tokens a line holds.
size_t count_tokens(const Line &line, bool commas)
{
    size_t n = 0;
    const char *p = line.begin;
    while (p < line.end) {
        while (p < line.end && is_separator(*p, commas))
            p++;
        if (p >= line.end)
            break;
        n++;
        while (p < line.end && !is_separator(*p, commas))
            p++;
    }
    return n;
}

bool parse_double(const char *token, double &out)
{
    char *end = nullptr;
    errno = 0;
    out = std::strtod(token, &end);
    // "nan" and "inf" are read as written (such points get status nonfinite), but a number
    // too large for a double (1e999) is a malformed file, not an infinity.
    if (errno == ERANGE && std::isinf(out))
        return false;
    return end != token && *end == '\0';
}

std::string where(const std::string &name, unsigned long long line)
{
    return name + ":" + std::to_string(line) + ": ";
}

// The start of a line, quoted for a message: at most 40 bytes, and every byte that is not
// printable ASCII (binary data, control characters, quotes) escaped as \xNN, so that a
// message never puts raw bytes on the user's terminal.
std::string shorten(const Line &line)
{
    size_t n = size_t(line.end - line.begin);
    std::string out = "\"";
    for (size_t i = 0; i < n && i < 40; i++) {
        unsigned char c = static_cast<unsigned char>(line.begin[i]);
        if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
            out += char(c);
        } else {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", c);
            out += hex;
        }
    }
    return out + (n > 40 ? "...\"" : "\"");
}

bool read_text(const char *data, size_t size, const std::string &name, std::vector<double> &xyz,
               std::string &error)
{
    LineReader lines(data, size);
    Line line;
    bool seen_data = false;
    std::string header; // the header line, for the message when no point follows it
    unsigned long long header_line = 0;
    xyz.reserve(std::min<size_t>(size / 2, size_t(1) << 26));
    while (lines.next(line)) {
        const char *p = line.begin;
        while (p < line.end && (*p == ' ' || *p == '\t'))
            p++;
        if (p == line.end || *p == '#')
            continue;
        char tok[3][64];
        bool too_long = false;
        size_t n = tokens(line, true, tok, 3, too_long);
        double v[3];
        bool numbers = n == 3 && !too_long;
        for (size_t i = 0; numbers && i < 3; i++)
            numbers = parse_double(tok[i], v[i]);
        if (!numbers) {
            double first = 0;
            if (!seen_data && !too_long && n > 0 && !parse_double(tok[0], first)) {
                seen_data = true; // a header line such as "x,y,z"
                header = shorten(line);
                header_line = lines.number();
                continue;
            }
            error = where(name, lines.number()) +
                    "expected a point \"x y z\" or \"x,y,z\" (three numbers), found " +
                    shorten(line);
            return false;
        }
        seen_data = true;
        xyz.insert(xyz.end(), v, v + 3);
    }
    // A file without a single point is no point cloud: most likely the wrong file, or
    // separators camproj does not read ("0;0;1"), which would otherwise pass as a header.
    if (xyz.empty()) {
        if (header_line)
            error = where(name, header_line) + "the file holds no points: its only line, " +
                    header + ", is not a point \"x y z\" or \"x,y,z\"";
        else
            error = name + ": the file holds no points";
        return false;
    }
    return true;
}

// ---- PLY ----

struct Property {
    std::string name;
    int type_size = 0; // bytes; 0 for a list
    char kind = 'f';   // 'i' signed, 'u' unsigned, 'f' float
    unsigned long long line = 0; // of its header line, for messages
};

struct Element {
    std::string name;
    unsigned long long count = 0;
    std::vector<Property> properties;
    unsigned long long line = 0;
};

bool scalar_type(const std::string &t, int &size, char &kind)
{
    static const struct {
        const char *name;
        int size;
        char kind;
    } types[] = {{"char", 1, 'i'},  {"int8", 1, 'i'},    {"uchar", 1, 'u'},  {"uint8", 1, 'u'},
                 {"short", 2, 'i'}, {"int16", 2, 'i'},   {"ushort", 2, 'u'}, {"uint16", 2, 'u'},
                 {"int", 4, 'i'},   {"int32", 4, 'i'},   {"uint", 4, 'u'},   {"uint32", 4, 'u'},
                 {"float", 4, 'f'}, {"float32", 4, 'f'}, {"double", 8, 'f'}, {"float64", 8, 'f'}};
    for (const auto &x : types)
        if (t == x.name) {
            size = x.size;
            kind = x.kind;
            return true;
        }
    return false;
}

double load_le(const unsigned char *p, const Property &prop)
{
    uint64_t bits = 0;
    for (int i = prop.type_size - 1; i >= 0; i--)
        bits = (bits << 8) | p[i];
    switch (prop.kind) {
    case 'u': return double(bits);
    case 'i': {
        int shift = 64 - 8 * prop.type_size;
        return double(int64_t(bits << shift) >> shift);
    }
    default:
        if (prop.type_size == 4) {
            uint32_t b32 = uint32_t(bits);
            float f;
            std::memcpy(&f, &b32, 4);
            return double(f);
        } else {
            double d;
            std::memcpy(&d, &bits, 8);
            return d;
        }
    }
}

const char *const kPositions[3] = {"x", "y", "z"};

// A PLY header, from the "ply" line to end_header: its format and elements, and where its
// body starts.
struct PlyHeader {
    bool binary = false;
    std::vector<Element> elements;
    const char *body = nullptr;
    unsigned long long lines = 0; // of the header
};

bool parse_header(const char *data, size_t size, const std::string &name, PlyHeader &header,
                  std::string &error)
{
    LineReader lines(data, size);
    Line line;
    lines.next(line); // "ply"
    bool binary = false, have_format = false, ended = false;
    std::vector<Element> elements;
    while (lines.next(line)) {
        char tok[4][64];
        bool too_long = false;
        size_t n = tokens(line, false, tok, 4, too_long);
        std::string err = where(name, lines.number());
        if (n == 0)
            continue;
        std::string key = tok[0];
        if (key == "end_header") {
            ended = true;
            break;
        }
        if (key == "comment" || key == "obj_info")
            continue;
        if (too_long) {
            error = err + "a header word is longer than 63 characters";
            return false;
        }
        if (key == "format") {
            std::string f = n > 1 ? tok[1] : "";
            if (f == "binary_big_endian") {
                error =
                    err +
                    "binary_big_endian PLY is not supported (ascii and binary_little_endian are)";
                return false;
            }
            if (f != "ascii" && f != "binary_little_endian") {
                error =
                    err + "expected \"format ascii 1.0\" or \"format binary_little_endian 1.0\"";
                return false;
            }
            binary = f == "binary_little_endian";
            have_format = true;
        } else if (key == "element") {
            Element e;
            char *end = nullptr;
            errno = 0;
            e.count = n == 3 ? std::strtoull(tok[2], &end, 10) : 0;
            if (n != 3 || *end != '\0' || errno == ERANGE || tok[2][0] == '-') {
                error = err + "expected \"element NAME COUNT\"";
                return false;
            }
            e.name = tok[1];
            e.line = lines.number();
            // Two elements of one name (a second "element vertex") would leave one unread.
            for (const Element &other : elements)
                if (other.name == e.name) {
                    error = err + "a second element \"" + e.name + "\" (the first at line " +
                            std::to_string(other.line) + ")";
                    return false;
                }
            elements.push_back(e);
        } else if (key == "property") {
            if (elements.empty()) {
                error = err + "a property before any element";
                return false;
            }
            Property prop;
            if (n >= 2 && std::string(tok[1]) == "list") {
                if (n < 4) {
                    error = err + "expected \"property list COUNT_TYPE ITEM_TYPE NAME\"";
                    return false;
                }
                prop.type_size = 0;
                prop.name = "(list)"; // its name may be past the words kept
            } else if (n == 3 && scalar_type(tok[1], prop.type_size, prop.kind)) {
                prop.name = tok[2];
            } else {
                error = err +
                        "expected \"property TYPE NAME\" with TYPE char, uchar, short, ushort, "
                        "int, uint, float or double (or int8 ... float64)";
                return false;
            }
            prop.line = lines.number();
            // A property twice in one element: which column would x be?
            for (const Property &other : elements.back().properties)
                if (prop.type_size != 0 && other.name == prop.name) {
                    error = err + "property \"" + prop.name + "\" appears twice in element \"" +
                            elements.back().name + "\" (the first at line " +
                            std::to_string(other.line) + ")";
                    return false;
                }
            elements.back().properties.push_back(prop);
        } else {
            error = err + "unexpected header line " + shorten(line);
            return false;
        }
    }
    if (!ended || !have_format) {
        error = where(name, lines.number()) +
                (ended ? "expected a format line" : "expected end_header");
        return false;
    }
    header.binary = binary;
    header.elements = std::move(elements);
    header.body = lines.position();
    header.lines = lines.number();
    return true;
}

// The vertices' properties `columns` (x, y, z or nx, ny, nz) of a PLY file, 3 per vertex.
bool read_ply(const char *data, size_t size, const std::string &name,
              const char *const columns[3], std::vector<double> &xyz,
              std::string &error)
{
    PlyHeader header;
    if (!parse_header(data, size, name, header, error))
        return false;
    const bool binary = header.binary;
    const char *body = header.body;
    size_t remaining = size_t(data + size - body);
    LineReader lines(body, remaining, header.lines);
    Line line;
    for (const Element &e : header.elements) {
        bool vertex = e.name == "vertex";
        int offsets[3] = {-1, -1, -1};
        const Property *props[3] = {nullptr, nullptr, nullptr};
        size_t stride = 0;
        bool has_list = false;
        for (size_t i = 0; i < e.properties.size(); i++) {
            const Property &p = e.properties[i];
            has_list |= p.type_size == 0;
            for (int c = 0; c < 3; c++)
                if (p.name == columns[c]) {
                    offsets[c] = binary ? int(stride) : int(i);
                    props[c] = &p;
                }
            stride += size_t(p.type_size);
        }
        if (!vertex) { // skipped: it precedes the vertices (or they were read)
            if (binary && has_list) {
                error = name + ": PLY element \"" + e.name +
                        "\" before the vertices has list properties; only such elements after the "
                        "vertices are supported";
                return false;
            }
            if (binary) {
                if (stride && e.count > remaining / stride) {
                    error = name + ": the file ends inside element \"" + e.name + "\"";
                    return false;
                }
                body += e.count * stride;
                remaining -= e.count * stride;
            } else {
                for (unsigned long long i = 0; i < e.count; i++)
                    if (!lines.next(line)) {
                        error = name + ": the file ends inside element \"" + e.name + "\"";
                        return false;
                    }
            }
            continue;
        }
        if (!props[0] || !props[1] || !props[2] || has_list) {
            error = name + ": the PLY vertex element needs " + columns[0] + ", " + columns[1] +
                    " and " + columns[2] + " properties and no lists";
            return false;
        }
        if (binary) {
            if (stride == 0 || e.count > remaining / stride) {
                error =
                    name + ": the file ends before its " + std::to_string(e.count) + " vertices";
                return false;
            }
            xyz.resize(size_t(e.count) * 3);
            const unsigned char *p = reinterpret_cast<const unsigned char *>(body);
            for (size_t i = 0; i < e.count; i++, p += stride)
                for (int c = 0; c < 3; c++)
                    xyz[3 * i + size_t(c)] = load_le(p + offsets[c], *props[c]);
        } else {
            xyz.reserve(std::min<size_t>(size_t(e.count), remaining / 6) * 3);
            size_t columns = e.properties.size();
            // Only the columns up to the last of x, y, z are kept; the rest are counted, so
            // that x, y, z may come after any number of other properties.
            size_t wanted = size_t(std::max({offsets[0], offsets[1], offsets[2]})) + 1;
            std::vector<char> storage(wanted * 64);
            char(*tok)[64] = reinterpret_cast<char(*)[64]>(storage.data());
            for (unsigned long long i = 0; i < e.count; i++) {
                if (!lines.next(line)) {
                    error = where(name, lines.number()) + "the file ends before its " +
                            std::to_string(e.count) + " vertices";
                    return false;
                }
                bool too_long = false;
                size_t n = tokens(line, false, tok, wanted, too_long);
                double v[3];
                bool ok = n == wanted && !too_long && count_tokens(line, false) == columns;
                for (int c = 0; ok && c < 3; c++)
                    ok = parse_double(tok[offsets[c]], v[c]);
                if (!ok) {
                    error = where(name, lines.number()) + "expected a vertex of " +
                            std::to_string(columns) + " numbers, found " + shorten(line);
                    return false;
                }
                xyz.insert(xyz.end(), v, v + 3);
            }
        }
        return true;
    }
    error = name + ": the PLY file has no vertex element";
    return false;
}

// A property of the vertex element as a column of the layout.
PlyColumn column_of(const Property &p, size_t offset)
{
    PlyColumn c;
    c.offset = offset;
    c.size = p.type_size;
    c.kind = p.kind;
    return c;
}

double load_column(const unsigned char *vertex, const PlyColumn &c)
{
    Property p;
    p.type_size = c.size;
    p.kind = c.kind;
    return load_le(vertex + c.offset, p);
}

void put_le(unsigned char *p, uint64_t bits, int bytes)
{
    for (int i = 0; i < bytes; i++)
        p[i] = static_cast<unsigned char>(bits >> (8 * i));
}

} // namespace

bool read_memory(const char *data, size_t size, const std::string &name, std::vector<double> &xyz,
                 std::string &error)
{
    xyz.clear();
    if (size >= 3 && std::memcmp(data, "ply", 3) == 0 &&
        (size == 3 || data[3] == '\n' || data[3] == '\r'))
        return read_ply(data, size, name, kPositions, xyz, error);
    return read_text(data, size, name, xyz, error);
}

bool read_normals_memory(const char *data, size_t size, const std::string &name,
                         std::vector<double> &normals, std::string &error)
{
    normals.clear();
    if (!(size >= 3 && std::memcmp(data, "ply", 3) == 0 &&
          (size == 3 || data[3] == '\n' || data[3] == '\r'))) {
        error = name + ": normals are read from a PLY file's nx, ny, nz properties";
        return false;
    }
    static const char *const normal_columns[3] = {"nx", "ny", "nz"};
    return read_ply(data, size, name, normal_columns, normals, error);
}

bool ply_vertex_layout(const char *data, size_t size, const std::string &name,
                       PlyVertexLayout &out, std::string &error)
{
    out = PlyVertexLayout();
    if (!(size >= 3 && std::memcmp(data, "ply", 3) == 0 &&
          (size == 3 || data[3] == '\n' || data[3] == '\r'))) {
        error = name + ": not a PLY file";
        return false;
    }
    PlyHeader header;
    if (!parse_header(data, size, name, header, error))
        return false;
    if (!header.binary) {
        error = name + ": an ascii PLY file; read in parts are binary_little_endian ones";
        return false;
    }
    size_t offset = size_t(header.body - data);
    for (const Element &e : header.elements) {
        size_t stride = 0;
        bool has_list = false;
        for (const Property &p : e.properties) {
            has_list |= p.type_size == 0;
            stride += size_t(p.type_size);
        }
        if (e.name != "vertex") {
            if (has_list) {
                error = name + ": PLY element \"" + e.name +
                        "\" before the vertices has list properties; only such elements after the "
                        "vertices are supported";
                return false;
            }
            if (stride && e.count > (SIZE_MAX - offset) / stride) {
                error = name + ": element \"" + e.name + "\" is too large";
                return false;
            }
            offset += size_t(e.count) * stride;
            continue;
        }
        static const char *const names[6] = {"x", "y", "z", "nx", "ny", "nz"};
        size_t at = 0;
        for (const Property &p : e.properties) {
            for (int c = 0; c < 6; c++)
                if (p.type_size != 0 && p.name == names[c])
                    out.columns[c] = column_of(p, at);
            at += size_t(p.type_size);
        }
        if (out.columns[0].size == 0 || out.columns[1].size == 0 || out.columns[2].size == 0 ||
            has_list || stride == 0) {
            error = name + ": the PLY vertex element needs x, y and z properties and no lists";
            return false;
        }
        out.has_normals =
            out.columns[3].size != 0 && out.columns[4].size != 0 && out.columns[5].size != 0;
        out.offset = offset;
        out.count = size_t(e.count);
        out.stride = stride;
        return true;
    }
    error = name + ": the PLY file has no vertex element";
    return false;
}

void ply_load_vertices(const PlyVertexLayout &layout, const unsigned char *vertices, size_t count,
                       bool normals, double *out)
{
    const int first = normals ? 3 : 0;
    for (size_t i = 0; i < count; i++, vertices += layout.stride)
        for (int c = 0; c < 3; c++)
            out[3 * i + size_t(c)] = load_column(vertices, layout.columns[first + c]);
}

namespace
{

// The bytes of the file at `path`, or of standard input for "-".
bool read_bytes(const std::string &path, std::vector<char> &data, std::string &name,
                std::string &error)
{
    bool is_stdin = path == "-";
    std::FILE *f = is_stdin ? stdin : std::fopen(path.c_str(), "rb");
    name = is_stdin ? "<stdin>" : path;
    if (!f) {
        error = path + ": cannot open: " + std::strerror(errno);
        return false;
    }
    data.clear();
    char chunk[1 << 16];
    size_t got;
    bool too_big = false;
    while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0) {
        if (data.size() + got > kMaxBytes) {
            too_big = true;
            break;
        }
        data.insert(data.end(), chunk, chunk + got);
    }
    bool failed = std::ferror(f) != 0;
    if (!is_stdin)
        std::fclose(f);
    if (too_big || failed) {
        error = name + (too_big ? ": larger than 4 GiB" : ": read error");
        return false;
    }
    return true;
}

} // namespace

bool read_file(const std::string &path, std::vector<double> &xyz, std::string &error)
{
    std::vector<char> data;
    std::string name;
    return read_bytes(path, data, name, error) &&
           read_memory(data.data(), data.size(), name, xyz, error);
}

bool read_file_with_normals(const std::string &path, std::vector<double> &xyz,
                            std::vector<double> &normals, std::string &error)
{
    std::vector<char> data;
    std::string name;
    return read_bytes(path, data, name, error) &&
           read_memory(data.data(), data.size(), name, xyz, error) &&
           read_normals_memory(data.data(), data.size(), name, normals, error);
}

Format format_from_path(const std::string &path)
{
    if (has_extension(path, ".ply"))
        return Format::Ply;
    if (has_extension(path, ".raw") || has_extension(path, ".f32") || has_extension(path, ".bin"))
        return Format::RawFloat32;
    return Format::Csv;
}

bool write_stream(std::FILE *out, Format format, const Projected &p)
{
    size_t n = p.status.size();
    if (format == Format::Csv) {
        std::fputs("u,v,depth,status\n", out);
        char line[160];
        for (size_t i = 0; i < n; i++) {
            char *q = line;
            const double values[3] = {p.uv[2 * i], p.uv[2 * i + 1], p.depth[i]};
            for (double v : values)
                q +=
                    std::isnan(v) ? std::snprintf(q, 8, "nan,") : std::snprintf(q, 32, "%.17g,", v);
            std::snprintf(
                q, 24, "%s\n",
                camproj_point_status_name(static_cast<camproj_point_status>(p.status[i])));
            std::fputs(line, out);
        }
    } else if (format == Format::Ply) {
        std::fprintf(
            out,
            "ply\nformat binary_little_endian 1.0\ncomment camproj project: pixels (u, v), "
            "camera-frame depth and status (0 ok, 1 behind_camera, 2 nonfinite, 3 "
            "out_of_domain, 5 outside_image)\nelement vertex %zu\nproperty double u\nproperty "
            "double v\n"
            "property double depth\nproperty uchar status\nend_header\n",
            n);
        unsigned char record[25];
        for (size_t i = 0; i < n; i++) {
            const double values[3] = {p.uv[2 * i], p.uv[2 * i + 1], p.depth[i]};
            for (int c = 0; c < 3; c++) {
                uint64_t bits;
                std::memcpy(&bits, &values[c], 8);
                put_le(record + 8 * c, bits, 8);
            }
            record[24] = p.status[i];
            std::fwrite(record, 1, sizeof record, out);
        }
    } else {
        unsigned char record[12];
        for (size_t i = 0; i < n; i++) {
            const float values[3] = {float(p.uv[2 * i]), float(p.uv[2 * i + 1]), float(p.depth[i])};
            for (int c = 0; c < 3; c++) {
                uint32_t bits;
                std::memcpy(&bits, &values[c], 4);
                put_le(record + 4 * c, bits, 4);
            }
            std::fwrite(record, 1, sizeof record, out);
        }
    }
    return std::ferror(out) == 0;
}

bool write(const std::string &path, Format format, const Projected &p, std::string &error)
{
    if (path == "-")
        return write_stream(stdout, format, p) && std::fflush(stdout) == 0;
    std::FILE *f = std::fopen(path.c_str(), "wb");
    if (!f) {
        error = path + ": cannot create: " + std::strerror(errno);
        return false;
    }
    std::vector<char> buffer(size_t(1) << 16);
    std::setvbuf(f, buffer.data(), _IOFBF, buffer.size());
    bool ok = write_stream(f, format, p);
    ok = std::fclose(f) == 0 && ok;
    if (!ok)
        error = path + ": write error: " + std::strerror(errno);
    return ok;
}

CloudWriter::~CloudWriter()
{
    if (f_ && f_ != stdout)
        std::fclose(f_);
}

bool CloudWriter::open(const std::string &path, size_t count, const Cloud &layout,
                       std::string &error)
{
    path_ = path;
    count_ = count;
    rgb_ = !layout.rgb.empty();
    extras_ = layout.extras.size();
    uint_extras_ = layout.uint_extras.size();
    f_ = path == "-" ? stdout : std::fopen(path.c_str(), "wb");
    if (!f_) {
        error = path + ": cannot create: " + std::strerror(errno);
        return false;
    }
    buffer_.resize(size_t(1) << 16);
    if (f_ != stdout)
        std::setvbuf(f_, buffer_.data(), _IOFBF, buffer_.size());
    std::fprintf(f_, "ply\nformat binary_little_endian 1.0\n");
    if (!layout.comment.empty())
        std::fprintf(f_, "comment %s\n", layout.comment.c_str());
    std::fprintf(f_, "element vertex %zu\nproperty double x\nproperty double y\nproperty double z\n",
                 count);
    if (rgb_)
        std::fputs("property uchar red\nproperty uchar green\nproperty uchar blue\n", f_);
    for (const auto &extra : layout.extras)
        std::fprintf(f_, "property uchar %s\n", extra.first.c_str());
    for (const auto &extra : layout.uint_extras)
        std::fprintf(f_, "property uint %s\n", extra.first.c_str());
    std::fputs("end_header\n", f_);
    return true;
}

void CloudWriter::write(const Cloud &part)
{
    const size_t n = part.xyz.size() / 3;
    std::vector<unsigned char> record(24 + (rgb_ ? 3 : 0) + extras_ + 4 * uint_extras_);
    for (size_t i = 0; i < n; i++) {
        for (int c = 0; c < 3; c++) {
            uint64_t bits;
            std::memcpy(&bits, &part.xyz[3 * i + size_t(c)], 8);
            put_le(record.data() + 8 * c, bits, 8);
        }
        size_t at = 24;
        if (rgb_)
            for (size_t c = 0; c < 3; c++)
                record[at++] = part.rgb[3 * i + c];
        for (const auto &extra : part.extras)
            record[at++] = extra.second[i];
        for (const auto &extra : part.uint_extras) {
            put_le(record.data() + at, extra.second[i], 4);
            at += 4;
        }
        std::fwrite(record.data(), 1, record.size(), f_);
    }
    written_ += n;
}

bool CloudWriter::close(std::string &error)
{
    if (written_ != count_) {
        error = path_ + ": " + std::to_string(written_) + " points written of the " +
                std::to_string(count_) + " its header holds";
        return false;
    }
    bool ok = std::ferror(f_) == 0;
    ok = (f_ == stdout ? std::fflush(f_) == 0 : std::fclose(f_) == 0) && ok;
    f_ = nullptr;
    if (!ok)
        error = path_ + ": write error: " + std::strerror(errno);
    return ok;
}

bool write_cloud(const std::string &path, const Cloud &cloud, std::string &error)
{
    CloudWriter writer;
    if (!writer.open(path, cloud.xyz.size() / 3, cloud, error))
        return false;
    writer.write(cloud);
    return writer.close(error);
}

} // namespace points_io
