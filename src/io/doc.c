/* YAML / JSON documents from libyaml's event parser (see doc.h). */
#include "io/doc.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include <yaml.h>

#include "core/error.h"

/* Bounds that keep a hostile file from exhausting the stack or memory: calibration files
 * hold a few hundred nodes, and one with 10^5 views has under 10^6. */
#define DOC_MAX_DEPTH 64
#define DOC_MAX_NODES ((size_t)1 << 21)

camproj_status cp_doc_error(const cp_doc *doc, unsigned line, const char *fmt, ...)
{
    char message[400];
    va_list args;
    va_start(args, fmt);
    vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    return cp_error(CAMPROJ_ERROR_PARSE, "%s:%u: %s", doc->name, line, message);
}

static void free_node(cp_doc_node *node)
{
    if (!node)
        return;
    for (size_t i = 0; i < node->count; i++)
        free_node(node->items[i]);
    free(node->items);
    free(node->tag);
    free(node->text);
    free(node);
}

void cp_doc_free(cp_doc *doc)
{
    if (!doc)
        return;
    free_node(doc->root);
    doc->root = NULL;
    doc->node_count = 0;
}

static char *copy_string(const unsigned char *s, size_t length)
{
    char *out = malloc(length + 1);
    if (out) {
        if (length)
            memcpy(out, s, length);
        out[length] = '\0';
    }
    return out;
}

static int append_item(cp_doc_node *parent, cp_doc_node *child)
{
    size_t n = parent->count; /* capacity: 4, then the next power of two */
    if (n == 0 || (n >= 4 && (n & (n - 1)) == 0)) {
        cp_doc_node **items = realloc(parent->items, (n ? 2 * n : 4) * sizeof *items);
        if (!items)
            return 0;
        parent->items = items;
    }
    parent->items[parent->count++] = child;
    return 1;
}

/* The parser's own message, which carries the position of the syntax error. */
static camproj_status syntax_error(const cp_doc *doc, const yaml_parser_t *parser)
{
    unsigned line = (unsigned)parser->problem_mark.line + 1;
    if (parser->error == YAML_MEMORY_ERROR)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory while parsing", doc->name);
    if (parser->context)
        return cp_doc_error(doc, line, "%s %s", parser->context,
                            parser->problem ? parser->problem : "syntax error");
    return cp_doc_error(doc, line, "%s", parser->problem ? parser->problem : "syntax error");
}

/* Keys in a mapping's order, for sorting by text. */
static int compare_keys(const void *a, const void *b)
{
    const cp_doc_node *ka = *(const cp_doc_node *const *)a, *kb = *(const cp_doc_node *const *)b;
    size_t n = ka->length < kb->length ? ka->length : kb->length;
    int c = memcmp(ka->text, kb->text, n);
    if (c != 0)
        return c;
    if (ka->length != kb->length)
        return ka->length < kb->length ? -1 : 1;
    return ka->line < kb->line ? -1 : ka->line > kb->line; /* the first one first */
}

/* A key given twice in one mapping is an error at its second line. Sorting a copy of the
 * keys keeps a hostile mapping of 10^6 keys at n log n. */
static camproj_status check_unique_keys(const cp_doc *doc, const cp_doc_node *map)
{
    const size_t n = map->count / 2;
    if (n < 2)
        return CAMPROJ_OK;
    const cp_doc_node **keys = malloc(n * sizeof *keys);
    if (!keys)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
    for (size_t i = 0; i < n; i++)
        keys[i] = map->items[2 * i];
    qsort(keys, n, sizeof *keys, compare_keys);
    camproj_status status = CAMPROJ_OK;
    for (size_t i = 1; i < n && status == CAMPROJ_OK; i++)
        if (keys[i]->length == keys[i - 1]->length &&
            memcmp(keys[i]->text, keys[i - 1]->text, keys[i]->length) == 0)
            status = cp_doc_error(doc, keys[i]->line,
                                  "the key \"%.60s\" appears twice in one mapping (also at line "
                                  "%u)",
                                  keys[i]->text, keys[i - 1]->line);
    free(keys);
    return status;
}

/* After the first document only the stream's end may come: JSON's `}garbage` and a second
 * YAML document are errors where they begin. */
static camproj_status check_nothing_follows(const cp_doc *doc, yaml_parser_t *parser)
{
    yaml_event_t event;
    if (!yaml_parser_parse(parser, &event))
        return syntax_error(doc, parser);
    const unsigned line = (unsigned)event.start_mark.line + 1;
    const bool end = event.type == YAML_STREAM_END_EVENT;
    yaml_event_delete(&event);
    if (!end)
        return cp_doc_error(doc, line,
                            "text after the end of the document (a calibration file holds one)");
    return CAMPROJ_OK;
}

static camproj_status build(cp_doc *doc, yaml_parser_t *parser)
{
    cp_doc_node *stack[DOC_MAX_DEPTH];
    size_t depth = 0;
    int in_document = 0;
    for (;;) {
        yaml_event_t event;
        if (!yaml_parser_parse(parser, &event))
            return syntax_error(doc, parser);
        unsigned line = (unsigned)event.start_mark.line + 1;
        camproj_status status = CAMPROJ_OK;
        cp_doc_node *node = NULL;
        int done = 0;
        switch (event.type) {
        case YAML_STREAM_END_EVENT:
            if (!doc->root)
                status = cp_doc_error(doc, line, "the file holds no document");
            done = 1;
            break;
        case YAML_DOCUMENT_START_EVENT: in_document = 1; break;
        case YAML_DOCUMENT_END_EVENT:
            /* A calibration is one document: what follows must be nothing. */
            status = check_nothing_follows(doc, parser);
            done = 1;
            break;
        case YAML_ALIAS_EVENT:
            status = cp_doc_error(doc, line, "YAML aliases are not supported in calibration files");
            break;
        case YAML_SCALAR_EVENT:
        case YAML_SEQUENCE_START_EVENT:
        case YAML_MAPPING_START_EVENT: {
            if (!in_document || ++doc->node_count > DOC_MAX_NODES) {
                status = cp_doc_error(doc, line, "more than %zu values", DOC_MAX_NODES);
                break;
            }
            node = calloc(1, sizeof *node);
            if (!node) {
                status = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
                break;
            }
            node->line = line;
            const yaml_char_t *tag = NULL;
            if (event.type == YAML_SCALAR_EVENT) {
                node->kind = CP_DOC_SCALAR;
                tag = event.data.scalar.tag;
                node->text = copy_string(event.data.scalar.value, event.data.scalar.length);
                node->length = event.data.scalar.length;
                node->quoted = event.data.scalar.style == YAML_SINGLE_QUOTED_SCALAR_STYLE ||
                               event.data.scalar.style == YAML_DOUBLE_QUOTED_SCALAR_STYLE;
                if (!node->text)
                    status = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
                else if (memchr(node->text, '\0', node->length))
                    status = cp_doc_error(doc, line,
                                          "a NUL character inside \"%.40s\": keys and values "
                                          "hold text only",
                                          node->text);
            } else if (event.type == YAML_SEQUENCE_START_EVENT) {
                node->kind = CP_DOC_SEQUENCE;
                tag = event.data.sequence_start.tag;
            } else {
                node->kind = CP_DOC_MAPPING;
                tag = event.data.mapping_start.tag;
            }
            if (status == CAMPROJ_OK && tag) {
                node->tag = copy_string(tag, strlen((const char *)tag));
                if (!node->tag)
                    status = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
            }
            cp_doc_node *added = node; /* still valid once the tree owns it */
            if (status == CAMPROJ_OK && depth > 0) {
                cp_doc_node *parent = stack[depth - 1];
                /* Keys are looked up by text: a key that is a collection cannot be. */
                if (parent->kind == CP_DOC_MAPPING && parent->count % 2 == 0 &&
                    node->kind != CP_DOC_SCALAR)
                    status = cp_doc_error(doc, line, "expected a plain key, found a %s",
                                          node->kind == CP_DOC_MAPPING ? "mapping" : "sequence");
                else if (!append_item(parent, node))
                    status = cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
                else
                    node = NULL; /* owned by the parent now */
            } else if (status == CAMPROJ_OK) {
                doc->root = node;
                node = NULL;
            }
            if (status == CAMPROJ_OK && event.type != YAML_SCALAR_EVENT) {
                if (depth == DOC_MAX_DEPTH)
                    status = cp_doc_error(doc, line, "values nested deeper than %d levels",
                                          DOC_MAX_DEPTH);
                else
                    stack[depth++] = added;
            }
            break;
        }
        case YAML_MAPPING_END_EVENT:
            if (depth > 0)
                status = check_unique_keys(doc, stack[--depth]);
            break;
        case YAML_SEQUENCE_END_EVENT:
            if (depth > 0)
                depth--;
            break;
        default: break;
        }
        free_node(node);
        yaml_event_delete(&event);
        if (status != CAMPROJ_OK)
            return status;
        if (done)
            return doc->root ? CAMPROJ_OK : cp_doc_error(doc, line, "the document is empty");
    }
}

camproj_status cp_doc_parse(const char *data, size_t size, const char *name, cp_doc *out)
{
    out->name = name;
    out->root = NULL;
    out->node_count = 0;
    /* A private copy: the OpenCV header line is blanked in place (keeping line numbers). */
    char *copy = malloc(size + 1);
    if (!copy)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", name);
    if (size)
        memcpy(copy, data, size);
    copy[size] = '\0';
    if (size >= 5 && memcmp(copy, "%YAML", 5) == 0)
        for (size_t i = 0; i < size && copy[i] != '\n' && copy[i] != '\r'; i++)
            copy[i] = ' ';
    yaml_parser_t parser;
    if (!yaml_parser_initialize(&parser)) {
        free(copy);
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", name);
    }
    yaml_parser_set_input_string(&parser, (const unsigned char *)copy, size);
    camproj_status status = build(out, &parser);
    yaml_parser_delete(&parser);
    free(copy);
    if (status != CAMPROJ_OK)
        cp_doc_free(out);
    return status;
}

const cp_doc_node *cp_doc_get(const cp_doc_node *map, const char *key)
{
    if (!map || map->kind != CP_DOC_MAPPING)
        return NULL;
    const size_t length = strlen(key);
    for (size_t i = 0; i + 1 < map->count; i += 2)
        if (map->items[i]->length == length && memcmp(map->items[i]->text, key, length) == 0)
            return map->items[i + 1];
    return NULL;
}

static const char *kind_name(cp_doc_kind kind)
{
    return kind == CP_DOC_MAPPING    ? "a mapping"
           : kind == CP_DOC_SEQUENCE ? "a sequence"
                                     : "a value";
}

camproj_status cp_doc_number(const cp_doc *doc, const cp_doc_node *node, const char *what,
                             double *out)
{
    if (node->kind != CP_DOC_SCALAR)
        return cp_doc_error(doc, node->line, "%s: expected a number, found %s", what,
                            kind_name(node->kind));
    const char *text = node->text;
    char *end = NULL;
    errno = 0;
    double value = strtod(text, &end);
    if (node->quoted || end == text || *end != '\0' || !isfinite(value) || errno == ERANGE)
        return cp_doc_error(doc, node->line, "%s: expected a finite number, found \"%.40s\"", what,
                            text);
    *out = value;
    return CAMPROJ_OK;
}

camproj_status cp_doc_integer(const cp_doc *doc, const cp_doc_node *node, const char *what,
                              long long lo, long long hi, long long *out)
{
    if (node->kind != CP_DOC_SCALAR)
        return cp_doc_error(doc, node->line, "%s: expected an integer, found %s", what,
                            kind_name(node->kind));
    char *end = NULL;
    errno = 0;
    long long value = strtoll(node->text, &end, 10);
    if (node->quoted || end == node->text || *end != '\0' || errno == ERANGE || value < lo ||
        value > hi)
        return cp_doc_error(doc, node->line,
                            "%s: expected an integer in [%lld, %lld], found \"%.40s\"", what, lo,
                            hi, node->text);
    *out = value;
    return CAMPROJ_OK;
}

camproj_status cp_doc_string(const cp_doc *doc, const cp_doc_node *node, const char *what,
                             char *out, size_t cap)
{
    if (node->kind != CP_DOC_SCALAR)
        return cp_doc_error(doc, node->line, "%s: expected a string, found %s", what,
                            kind_name(node->kind));
    size_t length = node->length;
    if (length >= cap)
        return cp_doc_error(doc, node->line, "%s: longer than %zu characters", what, cap - 1);
    memcpy(out, node->text, length + 1);
    return CAMPROJ_OK;
}

camproj_status cp_doc_matrix(const cp_doc *doc, const cp_doc_node *node, const char *what,
                             size_t expect_rows, size_t expect_cols, double **data, size_t *rows,
                             size_t *cols)
{
    *data = NULL;
    const cp_doc_node *values = node;
    long long r = -1, c = -1;
    if (node->kind == CP_DOC_MAPPING) {
        const cp_doc_node *nr = cp_doc_get(node, "rows"), *nc = cp_doc_get(node, "cols");
        values = cp_doc_get(node, "data");
        if (!nr || !nc || !values)
            return cp_doc_error(doc, node->line, "%s: expected a matrix with rows, cols and data",
                                what);
        CP_TRY(cp_doc_integer(doc, nr, what, 0, 1 << 24, &r));
        CP_TRY(cp_doc_integer(doc, nc, what, 0, 1 << 24, &c));
    }
    if (values->kind != CP_DOC_SEQUENCE)
        return cp_doc_error(doc, values->line, "%s: expected a sequence of numbers, found %s", what,
                            kind_name(values->kind));
    size_t n = values->count;
    if (r < 0) { /* a plain sequence */
        c = (long long)(expect_cols ? expect_cols : n);
        r = c ? (long long)(n / (size_t)c) : 0;
        if (expect_cols && n % expect_cols != 0)
            return cp_doc_error(doc, values->line,
                                "%s: expected rows of %zu numbers, found %zu numbers", what,
                                expect_cols, n);
    }
    if ((size_t)r * (size_t)c != n)
        return cp_doc_error(doc, values->line, "%s: expected %lld numbers (%lld x %lld), found %zu",
                            what, r * c, r, c, n);
    if ((expect_rows && (size_t)r != expect_rows) || (expect_cols && (size_t)c != expect_cols))
        return cp_doc_error(doc, node->line, "%s: expected a %zu x %zu matrix, found %lld x %lld",
                            what, expect_rows ? expect_rows : (size_t)r,
                            expect_cols ? expect_cols : (size_t)c, r, c);
    double *out = malloc((n ? n : 1) * sizeof *out);
    if (!out)
        return cp_error(CAMPROJ_ERROR_OUT_OF_MEMORY, "%s: out of memory", doc->name);
    for (size_t i = 0; i < n; i++) {
        camproj_status status = cp_doc_number(doc, values->items[i], what, &out[i]);
        if (status != CAMPROJ_OK) {
            free(out);
            return status;
        }
    }
    *data = out;
    *rows = (size_t)r;
    *cols = (size_t)c;
    return CAMPROJ_OK;
}

camproj_status cp_doc_fixed_matrix(const cp_doc *doc, const char *key, size_t rows, size_t cols,
                                   double *out, bool *present)
{
    const cp_doc_node *node = cp_doc_get(doc->root, key);
    if (present)
        *present = node != NULL;
    if (!node)
        return CAMPROJ_OK;
    double *data = NULL;
    size_t r = 0, c = 0;
    CP_TRY(cp_doc_matrix(doc, node, key, rows, cols, &data, &r, &c));
    memcpy(out, data, rows * cols * sizeof *data);
    free(data);
    return CAMPROJ_OK;
}
