/* Arguments every call parses: a name among choices, optional numbers, and `out=` tuples
 * of arrays. */
#include <string.h>

#include "camproj_python.h"

int cpy_optional_double(PyObject *value, double *out)
{
    if (value == Py_None)
        return 0;
    double v = PyFloat_AsDouble(value);
    if (v == -1.0 && PyErr_Occurred())
        return -1;
    *out = v;
    return 0;
}

int cpy_parse_choice(PyObject *value, const char *arg, const char *const *names, int fallback)
{
    if (!value || value == Py_None)
        return fallback;
    const char *s = PyUnicode_Check(value) ? PyUnicode_AsUTF8(value) : NULL;
    if (s) {
        for (int i = 0; names[i]; i++)
            if (strcmp(s, names[i]) == 0)
                return i;
    }
    PyErr_Clear();
    char allowed[256] = "";
    for (int i = 0; names[i]; i++) {
        strncat(allowed, i ? ", '" : "'", sizeof allowed - strlen(allowed) - 1);
        strncat(allowed, names[i], sizeof allowed - strlen(allowed) - 1);
        strncat(allowed, "'", sizeof allowed - strlen(allowed) - 1);
    }
    PyErr_Format(PyExc_ValueError, "%s must be one of %s, not %R", arg, allowed, value);
    return -1;
}

int cpy_out_items(PyObject *out, size_t min, size_t n, const char *what, PyObject **items)
{
    for (size_t i = 0; i < n; i++)
        items[i] = NULL;
    /* A tuple or a list: its items are owned by `out`, which the call's arguments hold. */
    if (!PyTuple_Check(out) && !PyList_Check(out)) {
        PyErr_Format(PyExc_TypeError, "out must be a tuple %s, not %.80s", what, Py_TYPE(out)->tp_name);
        return -1;
    }
    size_t got = (size_t)PySequence_Fast_GET_SIZE(out);
    if (got < min || got > n) {
        PyErr_Format(PyExc_ValueError, "out must be a tuple %s, not of %zu entries", what, got);
        return -1;
    }
    for (size_t i = 0; i < got; i++)
        items[i] = PySequence_Fast_GET_ITEM(out, i);
    return 0;
}

int cpy_parse_format(PyObject *value, const char *const *names)
{
    if (!value || value == Py_None)
        return 0;
    const char *s = PyUnicode_Check(value) ? PyUnicode_AsUTF8(value) : NULL;
    if (s && strcmp(s, "auto") == 0)
        return 0;
    PyErr_Clear();
    int i = cpy_parse_choice(value, "format", names, -1);
    return i < 0 ? -1 : i + 1;
}
