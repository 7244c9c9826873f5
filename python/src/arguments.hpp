#pragma once
// Python arguments checked and converted by hand (docs/python.md "Errors"):
// each refusal names its keyword and the value it got, as an hrc error. The
// bindings take py::object rather than typed parameters because pybind11's
// own conversions let a bool pass for a number and an index, and refuse
// anything else with a TypeError that prints the binding's signature.

#include "hrc/error.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"
#include "hrc/text.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace hrc::python {

namespace py = pybind11;

/// An argument of the wrong type: hrc.ArgumentTypeError, a ParameterError and a TypeError.
class ArgumentTypeError : public ParameterError {
public:
    using ParameterError::ParameterError;
};

/// The value as a message shows it: its repr, at most 60 characters (a
/// broken __repr__ shows the type's name).
inline std::string describe(py::handle value) {
    std::string text;
    try {
        text = py::repr(value).cast<std::string>();
    } catch (const py::error_already_set&) {
        text = "<" + py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>() + " object>";
    }
    return text.size() > 60 ? text.substr(0, 57) + "..." : text;
}

/// "KEYWORD: VALUE is not WHAT", as an ArgumentTypeError.
[[noreturn]] inline void wrong_type(std::string_view keyword, py::handle value, std::string_view what) {
    throw ArgumentTypeError(std::string(keyword),
                            std::string(keyword) + ": " + describe(value) + " is not " + std::string(what));
}

/// True and False, numpy's too: never a number or an index here (True as 1
/// would hide a mistake).
inline bool is_bool(py::handle value) {
    if (PyBool_Check(value.ptr())) return true;
    const PyTypeObject* type = Py_TYPE(value.ptr());
    return std::string_view(type->tp_name) == "numpy.bool_";
}

/// A whole number: an int or another numbers.Integral (numpy's integers), not a bool.
inline bool is_integer(py::handle value) {
    if (PyLong_Check(value.ptr())) return !PyBool_Check(value.ptr());
    if (PyFloat_Check(value.ptr()) || PyUnicode_Check(value.ptr()) || is_bool(value)) return false;
    return py::isinstance(value, py::module_::import("numbers").attr("Integral"));
}

/// An int, a float or another numbers.Real (numpy's numbers), not a bool.
inline bool is_real(py::handle value) {
    if (PyFloat_Check(value.ptr())) return true;
    if (PyLong_Check(value.ptr())) return !PyBool_Check(value.ptr());
    if (PyUnicode_Check(value.ptr()) || is_bool(value)) return false;
    return py::isinstance(value, py::module_::import("numbers").attr("Real"));
}

/// A Python number as a double; ArgumentTypeError naming the keyword otherwise.
inline double number_argument(py::handle value, std::string_view keyword) {
    if (!is_real(value)) wrong_type(keyword, value, "a number");
    const double v = PyFloat_AsDouble(value.ptr());
    if (v == -1.0 && PyErr_Occurred()) {  // an int beyond a double's range
        PyErr_Clear();
        throw ParameterError(std::string(keyword),
                             std::string(keyword) + ": " + describe(value) + " is beyond a double's range");
    }
    return v;
}

/// A whole number in [low, high]; `range` says what the values are (default "in [low, high]").
inline long long integer_argument(py::handle value, std::string_view keyword, long long low, long long high,
                                  std::string_view range = {}) {
    if (!is_integer(value)) wrong_type(keyword, value, "an integer");
    const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
    if (!index) throw py::error_already_set();
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    if (overflow == 0 && v >= low && v <= high) return v;
    const std::string in =
        range.empty() ? "in [" + std::to_string(low) + ", " + std::to_string(high) + "]" : std::string(range);
    throw ParameterError(std::string(keyword), std::string(keyword) + ": " + describe(value) + " is not " + in);
}

/// A task's layout index in [0, count), or -1 too with `none`; the refusal gives the range.
inline TaskIndex task_index_argument(py::handle value, std::string_view keyword, std::size_t count, bool none = false) {
    const long long first = none ? -1 : 0, last = static_cast<long long>(count) - 1;
    if (PyLong_CheckExact(value.ptr())) {  // the usual case, first: a hook's index
        int overflow = 0;
        const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
        if (overflow == 0 && v >= first && v <= last) return static_cast<TaskIndex>(v);
    }
    const std::string range = std::string(none ? "-1 (none) or " : "") + "a task's layout index, 0 to " +
                              std::to_string(last) + " (the layout has " + std::to_string(count) + " tasks)";
    return static_cast<TaskIndex>(integer_argument(value, keyword, first, last, range));
}

inline bool bool_argument(py::handle value, std::string_view keyword) {
    if (!is_bool(value)) wrong_type(keyword, value, "True or False");
    return PyObject_IsTrue(value.ptr()) == 1;
}

inline std::string string_argument(py::handle value, std::string_view keyword) {
    if (!PyUnicode_Check(value.ptr())) wrong_type(keyword, value, "a string");
    Py_ssize_t size = 0;
    const char* text = PyUnicode_AsUTF8AndSize(value.ptr(), &size);
    if (!text) {  // a lone surrogate
        PyErr_Clear();
        throw ParameterError(std::string(keyword),
                             std::string(keyword) + ": " + describe(value) + " is not text that UTF-8 can hold");
    }
    return std::string(text, static_cast<std::size_t>(size));
}

/// A file's path: a str or an os.PathLike naming one.
inline std::string path_argument(py::handle value, std::string_view keyword) {
    if (PyUnicode_Check(value.ptr())) return string_argument(value, keyword);
    if (!py::hasattr(value, "__fspath__")) wrong_type(keyword, value, "a path (a str or an os.PathLike)");
    const py::object path = py::reinterpret_steal<py::object>(PyOS_FSPath(value.ptr()));
    if (!path) throw py::error_already_set();
    if (!PyUnicode_Check(path.ptr())) wrong_type(keyword, value, "a path as text (its __fspath__ gives bytes)");
    return string_argument(path, keyword);
}

inline py::dict dict_argument(py::handle value, std::string_view keyword) {
    if (!PyDict_Check(value.ptr())) wrong_type(keyword, value, "a dict");
    return py::reinterpret_borrow<py::dict>(value);
}

/// A list, a tuple or another sequence that is not text (a str is a sequence of letters, never meant here).
inline py::sequence sequence_argument(py::handle value, std::string_view keyword, std::string_view what) {
    if (PyUnicode_Check(value.ptr()) || PyBytes_Check(value.ptr()) || !PySequence_Check(value.ptr()))
        wrong_type(keyword, value, what);
    return py::reinterpret_borrow<py::sequence>(value);
}

/// A point (x, y) of two finite numbers: a tuple, a list or a numpy array of two.
inline Vec2 point_argument(py::handle value, std::string_view keyword) {
    const py::sequence s = sequence_argument(value, keyword, "a point (x, y)");
    if (py::len(s) != 2) wrong_type(keyword, value, "a point (x, y) of two numbers");
    const py::object x = s[0], y = s[1];
    if (!is_real(x) || !is_real(y)) wrong_type(keyword, value, "a point (x, y) of two numbers");
    const Vec2 p(number_argument(x, keyword), number_argument(y, keyword));
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
        throw ParameterError(std::string(keyword),
                             std::string(keyword) + ": " + describe(value) + " is not a point of finite numbers");
    return p;
}

inline std::vector<std::string> string_list_argument(py::handle value, std::string_view keyword) {
    const py::sequence s = sequence_argument(value, keyword, "a list of task ids");
    std::vector<std::string> out;
    for (const py::handle item : s) {
        if (!PyUnicode_Check(item.ptr()))
            throw ArgumentTypeError(std::string(keyword), std::string(keyword) + ": " + describe(item) +
                                                              " in it is not a task id (a string)");
        out.push_back(string_argument(item, keyword));
    }
    return out;
}

inline std::vector<TaskIndex> index_list_argument(py::handle value, std::string_view keyword, std::size_t count) {
    const py::sequence s = sequence_argument(value, keyword, "a list of task indices");
    std::vector<TaskIndex> out;
    for (const py::handle item : s) out.push_back(task_index_argument(item, keyword, count));
    return out;
}

/// A seed: a whole number from 0 to `max_seed` (`max_text` says it, e.g. "2^53 - 1").
inline std::uint64_t seed_argument(py::handle value, std::string_view keyword, std::uint64_t max_seed,
                                   std::string_view max_text) {
    const auto refuse = [&]() -> std::uint64_t {
        const std::string range =
            "a seed (a whole number from 0 to " + std::string(max_text) + " = " + std::to_string(max_seed) + ")";
        if (!is_integer(value)) wrong_type(keyword, value, range);
        throw ParameterError(std::string(keyword), std::string(keyword) + ": " + describe(value) + " is not " + range);
    };
    if (!is_integer(value)) return refuse();
    const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
    if (!index) throw py::error_already_set();
    const unsigned long long v = PyLong_AsUnsignedLongLong(index.ptr());
    if (v == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {  // negative, or beyond 64 bits
        PyErr_Clear();
        return refuse();
    }
    if (v > max_seed) return refuse();
    return v;
}

/// A layout: an hrc.Layout, never a path here (the Python functions that take paths load them first).
inline const Layout& layout_argument(py::handle value, std::string_view keyword) {
    if (!py::isinstance<Layout>(value))
        wrong_type(keyword, value,
                   "a Layout (hrc.stimulus, hrc.load_layout, hrc.parse_layout or hrc.layout_from_dict make one)");
    return value.cast<const Layout&>();
}

/// Rows (t, x, y) or (x, y) of real numbers, an array or nested lists, as a trajectory.
inline Trajectory trajectory_argument(py::handle value, std::string_view keyword) {
    const std::string what = "an array of rows (t, x, y) or (x, y) of numbers, shape (n, 3) or (n, 2)";
    if (PyUnicode_Check(value.ptr()) || PyBytes_Check(value.ptr())) wrong_type(keyword, value, what);
    const py::object asarray = py::module_::import("numpy").attr("asarray");  // numpy missing: its own error
    py::array a;
    try {
        a = asarray(value);
    } catch (const py::error_already_set&) {  // ragged rows, say
        wrong_type(keyword, value, what);
    }
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
        wrong_type(keyword, value, what + " (its dtype: " + describe(a.dtype()) + ")");
    if (a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 2))
        throw ParameterError(std::string(keyword), std::string(keyword) + ": " + what + ", not an array of shape " +
                                                       describe(a.attr("shape")));
    const auto rows = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!rows) throw py::error_already_set();
    const auto r = rows.unchecked<2>();
    const bool timed = a.shape(1) == 3;
    Trajectory t;
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
        for (py::ssize_t j = 0; j < a.shape(1); ++j)
            if (!std::isfinite(r(i, j)))
                throw ParameterError(std::string(keyword), std::string(keyword) + ": row " + std::to_string(i) +
                                                               " has " + number(r(i, j)) + ", not a finite number");
        t.push_back({timed ? r(i, 0) : static_cast<double>(i), Vec2(r(i, timed ? 1 : 0), r(i, timed ? 2 : 1))});
    }
    return t;
}

}  // namespace hrc::python
