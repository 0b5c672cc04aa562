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

/* The extension module NAME with the method table METHODS and the docstring DOC. */
#define PMSING_MODULE(NAME, DOC, METHODS)                                                 \
    static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, #NAME, DOC, -1, METHODS}; \
    PyMODINIT_FUNC PyInit_##NAME(void) { return PyModule_Create(&module); }

#endif
