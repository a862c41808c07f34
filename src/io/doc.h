/* Internal: a YAML or JSON document as a tree of nodes that remember their line, built
 * from libyaml's event stream, and the typed accessors the calibration readers share.
 *
 * JSON is read through libyaml too (JSON is the flow subset of YAML): JSON libraries
 * report a position only for syntax errors, and a calibration reader needs the line of
 * every value it rejects. */
#ifndef CAMPROJ_IO_DOC_H
#define CAMPROJ_IO_DOC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "camproj/status.h"

typedef enum cp_doc_kind {
    CP_DOC_SCALAR = 0,
    CP_DOC_SEQUENCE = 1,
    CP_DOC_MAPPING = 2,
} cp_doc_kind;

typedef struct cp_doc_node {
    cp_doc_kind kind;
    unsigned line; /* 1-based */
    char *tag;     /* as libyaml resolved it ("tag:yaml.org,2002:opencv-matrix"), or NULL */
    char *text;    /* scalars: the value, NUL-terminated (a NUL inside is refused) */
    size_t length; /* scalars: strlen(text) */
    int quoted;    /* scalars: written in quotes (so a string, never a number) */
    /* Sequences: `count` items. Mappings: `count` entries, keys at 2i, values at 2i + 1. */
    size_t count;
    struct cp_doc_node **items;
} cp_doc_node;

typedef struct cp_doc {
    const char *name; /* for messages; not owned */
    cp_doc_node *root;
    size_t node_count;
} cp_doc;

/* Parses `size` bytes. A first line starting with "%YAML" (OpenCV writes "%YAML:1.0",
 * which is not YAML) is blanked first. Refused, as PARSE errors naming the file and the
 * line: aliases; documents nested deeper than 64 or holding more than 2^21 nodes; a key
 * that appears twice in one mapping (readers disagree on which one wins: PyYAML and
 * OpenCV keep the last, others the first); a NUL character inside any key or value (it
 * would cut the name short where C compares it); anything but whitespace and comments
 * after the first document (JSON's `}garbage`, a second YAML document). */
camproj_status cp_doc_parse(const char *data, size_t size, const char *name, cp_doc *out);
void cp_doc_free(cp_doc *doc);

/* PARSE error "NAME:LINE: message". */
camproj_status cp_doc_error(const cp_doc *doc, unsigned line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* The value of `key` in a mapping, or NULL (also when `map` is not a mapping). */
const cp_doc_node *cp_doc_get(const cp_doc_node *map, const char *key);

/* A scalar as a finite double / an integer in [lo, hi]; `what` names it in errors. */
camproj_status cp_doc_number(const cp_doc *doc, const cp_doc_node *node, const char *what,
                             double *out);
camproj_status cp_doc_integer(const cp_doc *doc, const cp_doc_node *node, const char *what,
                              long long lo, long long hi, long long *out);
/* A scalar string (quoted or not) copied into `out` of `cap` bytes. */
camproj_status cp_doc_string(const cp_doc *doc, const cp_doc_node *node, const char *what,
                             char *out, size_t cap);

/* A matrix: a mapping with rows, cols and data (OpenCV's !!opencv-matrix, JSON's
 * "type_id": "opencv-matrix", ROS's matrices), or a plain sequence of numbers, which is
 * read as rows of `expect_cols` (one row when that is 0). `expect_rows` / `expect_cols`
 * of 0 accept any. `*data` (rows * cols doubles, row-major) is the caller's to free. */
camproj_status cp_doc_matrix(const cp_doc *doc, const cp_doc_node *node, const char *what,
                             size_t expect_rows, size_t expect_cols, double **data, size_t *rows,
                             size_t *cols);

/* The `rows` x `cols` matrix under `key` of the root mapping into `out` (row-major), if the
 * key is there; `*present` (may be NULL) says whether it was. */
camproj_status cp_doc_fixed_matrix(const cp_doc *doc, const char *key, size_t rows, size_t cols,
                                   double *out, bool *present);

#endif
