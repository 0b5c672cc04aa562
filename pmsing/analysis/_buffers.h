/* Shared by pmsing's C loops: a contiguous buffer of one item format (or a one-line TypeError), and
 * the module definition every loop's extension needs. */
#ifndef PMSING_BUFFERS_H
#define PMSING_BUFFERS_H

#include <Python.h>
#include <string.h>

static int get_buffer(PyObject *obj, Py_buffer *view, const char *format, Py_ssize_t itemsize, int writable,
                      const char *name)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)) < 0)
        return -1;
    if (view->itemsize != itemsize || view->format == NULL || strcmp(view->format, format) != 0) {
        PyErr_Format(PyExc_TypeError, "%s: a contiguous array of '%s' expected", name, format);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* The item size of a buffer format: "d" double, "l" long, "i" int, "b" signed char. */
static inline Py_ssize_t format_size(const char *format)
{
    switch (format[0]) {
    case 'd':
        return (Py_ssize_t)sizeof(double);
    case 'i':
        return (Py_ssize_t)sizeof(int);
    case 'b':
        return 1;
    default:
        return (Py_ssize_t)sizeof(long);
    }
}

/* get_buffer for objects[0..count-1] into views[0..count-1], item format formats[i] (format_size),
 * writable from index first_writable on; on failure the views taken are released again. */
static inline int get_buffers(PyObject *const *objects, Py_buffer *views, const char *const *formats, const char *const *names,
                       int count, int first_writable)
{
    for (int i = 0; i < count; i++) {
        Py_ssize_t size = format_size(formats[i]);
        if (get_buffer(objects[i], &views[i], formats[i], size, i >= first_writable, names[i]) < 0) {
            while (i-- > 0)
                PyBuffer_Release(&views[i]);
            return -1;
        }
    }
    return 0;
}

static inline void release_buffers(Py_buffer *views, int count)
{
    for (int i = 0; i < count; i++)
        PyBuffer_Release(&views[i]);
}

/* The extension module NAME with the method table METHODS and the docstring DOC. */
#define PMSING_MODULE(NAME, DOC, METHODS)                                                 \
    static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, #NAME, DOC, -1, METHODS}; \
    PyMODINIT_FUNC PyInit_##NAME(void) { return PyModule_Create(&module); }

#endif
