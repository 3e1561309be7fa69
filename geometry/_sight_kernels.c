/* Compiled kernels of the sight-ray path (see geometry/sight_kernels.py, their typed front).
 *
 * first_hits: rays through an Embree 4 triangle scene, sixteen at a time (rtcIntersect16,
 *   called through the address geometry/embree.py resolved), each ray's first mesh and its
 *   distance computed again in double precision from the face's plane.
 * in_view: which points lie in an agent's field of view and range, without angles (every half
 *   field under 90 degrees), with the vectors from the eye and their lengths.
 *
 * The arithmetic is the numpy code's it replaced, operation for operation (built with
 * -ffp-contract=off, so that no product and sum are fused into one rounding): the same inputs
 * give the same bits.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

/* ---- arrays through the buffer protocol ------------------------------------------------- */

typedef struct {
    Py_buffer view;
    int held;
} Array;

enum Kind { FLOAT64, INT64, INT32_KIND };

static const char *kind_name(enum Kind kind) {
    switch (kind) {
    case FLOAT64: return "float64";
    case INT64: return "int64";
    default: return "int32";
    }
}

static int format_is(const char *format, enum Kind kind) {
    if (format == NULL) return 0;
    if (*format == '<' || *format == '=' || *format == '@') format++;
    if (format[0] == '\0' || format[1] != '\0') return 0;
    switch (kind) {
    case FLOAT64: return format[0] == 'd';
    case INT64: return format[0] == 'l' || format[0] == 'q';
    default: return format[0] == 'i';
    }
}

/* Take obj as a C-contiguous array of kind, shape (rows, cols) (cols 0: one dimension;
 * rows -1: any). On failure a ValueError names the argument. */
static int take(PyObject *obj, Array *array, const char *name, enum Kind kind, int writable,
                Py_ssize_t rows, Py_ssize_t cols) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    array->held = 0;
    if (PyObject_GetBuffer(obj, &array->view, flags) < 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: not a C-contiguous%s %s array", name,
                     writable ? " writable" : "", kind_name(kind));
        return -1;
    }
    array->held = 1;
    Py_buffer *v = &array->view;
    int ndim = cols ? 2 : 1;
    if (!format_is(v->format, kind) || v->ndim != ndim ||
        (rows >= 0 && v->shape[0] != rows) || (cols && v->shape[1] != cols)) {
        PyErr_Format(PyExc_ValueError, "%s: expected a %s array of shape (%zd%s), got format %s, %d dimension(s)",
                     name, kind_name(kind), rows, cols ? ", 3" : ",", v->format ? v->format : "?",
                     v->ndim);
        return -1;
    }
    return 0;
}

static void release(Array *arrays, int count) {
    for (int k = 0; k < count; k++) {
        if (arrays[k].held) PyBuffer_Release(&arrays[k].view);
    }
}

static Py_ssize_t rows_of(const Array *array) { return array->view.shape[0]; }

/* ---- first_hits --------------------------------------------------------------------------- */

#define LANES 16
/* RTCRayHit16's 4-byte fields, structure of arrays (see geometry/embree.py): ray org_x..z,
 * tnear, dir_x..z, time, tfar, mask, id, flags; hit Ng_x..z, u, v, primID, geomID, instID,
 * instPrimID; 24 rows so that a library built with more instance levels still writes inside. */
#define FIELDS 24
enum { ORG = 0, TNEAR = 3, DIR = 4, TIME = 7, TFAR = 8, MASK = 9, ID = 10, FLAGS = 11, PRIM = 17,
       GEOM = 18 };

typedef struct {
    union {
        float f[FIELDS][LANES];
        int32_t i[FIELDS][LANES];
    };
} __attribute__((aligned(64))) Packet;

typedef void (*Intersect16)(const int32_t *valid, void *scene, void *rayhit, void *arguments);

typedef struct {
    Intersect16 intersect;
    void *scene;
    const double *origins, *directions, *offset, *vertices;
    const int64_t *faces, *owner;
    double scale, min_distance;
    int64_t *index;
    double *distance;
    Py_ssize_t count;
} FirstHits;

/* One ray's distance to the plane of the face it hit, in double precision (the plane through
 * the face's first vertex, normal to the cross product of its edges from it); along the plane,
 * the distance to the face's centre instead. */
static double plane_distance(const FirstHits *job, int64_t face, const double *o, const double *d) {
    const int64_t *f = job->faces + 3 * face;
    const double *p = job->vertices + 3 * f[0], *p1 = job->vertices + 3 * f[1],
                 *p2 = job->vertices + 3 * f[2];
    double a[3] = {p1[0] - p[0], p1[1] - p[1], p1[2] - p[2]};
    double b[3] = {p2[0] - p[0], p2[1] - p[1], p2[2] - p[2]};
    double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double along = (p[0] - o[0]) * n[0] + (p[1] - o[1]) * n[1] + (p[2] - o[2]) * n[2];
    double t = along / (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]);
    if (isfinite(t)) return t;
    double c[3];
    for (int axis = 0; axis < 3; axis++) c[axis] = (p[axis] + p1[axis] + p2[axis]) / 3.0;
    return (c[0] - o[0]) * d[0] + (c[1] - o[1]) * d[1] + (c[2] - o[2]) * d[2];
}

static void first_hits_run(const FirstHits *job) {
    Packet packet;
    int32_t valid[LANES];
    double unit[LANES][3];
    memset(&packet, 0, sizeof packet);
    for (Py_ssize_t start = 0; start < job->count; start += LANES) {
        int lanes = (int)(job->count - start < LANES ? job->count - start : LANES);
        for (int lane = 0; lane < LANES; lane++) {
            valid[lane] = 0;
            packet.i[PRIM][lane] = -1;
            packet.i[GEOM][lane] = -1;
            packet.f[TFAR][lane] = INFINITY;
            packet.i[MASK][lane] = -1;
            packet.f[TNEAR][lane] = 0.0f;
            packet.f[TIME][lane] = 0.0f;
            packet.i[ID][lane] = 0;
            packet.i[FLAGS][lane] = 0;
        }
        for (int lane = 0; lane < lanes; lane++) {
            const double *o = job->origins + 3 * (start + lane);
            const double *d = job->directions + 3 * (start + lane);
            double norm = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            /* a zero or non-finite direction, or a non-finite origin: no hit */
            if (!(norm > 0) || !isfinite(norm + (o[0] + o[1] + o[2]))) continue;
            valid[lane] = -1;
            for (int axis = 0; axis < 3; axis++) {
                unit[lane][axis] = d[axis] / norm;
                packet.f[ORG + axis][lane] =
                    (float)((o[axis] - job->offset[axis]) * job->scale);
                packet.f[DIR + axis][lane] = (float)unit[lane][axis];
            }
        }
        job->intersect(valid, job->scene, &packet, NULL);
        for (int lane = 0; lane < lanes; lane++) {
            Py_ssize_t ray = start + lane;
            int32_t face = packet.i[PRIM][lane];
            job->index[ray] = -1;
            job->distance[ray] = INFINITY;
            if (!valid[lane] || face < 0 || packet.i[GEOM][lane] < 0) continue;
            double t = plane_distance(job, face, job->origins + 3 * ray, unit[lane]);
            /* Embree's single precision may report a hit a hair behind the origin */
            if (t <= job->min_distance) continue;
            job->index[ray] = job->owner[face];
            job->distance[ray] = t;
        }
    }
}

static PyObject *first_hits(PyObject *self, PyObject *args) {
    (void)self;
    unsigned long long intersect, scene;
    double scale, min_distance;
    PyObject *o[8];
    if (!PyArg_ParseTuple(args, "KKOOOdOOOdOO", &intersect, &scene, &o[0], &o[1], &o[2], &scale,
                          &o[3], &o[4], &o[5], &min_distance, &o[6], &o[7])) {
        return NULL;
    }
    if (!intersect || !scene) {
        PyErr_SetString(PyExc_ValueError, "first_hits: no intersect function or no scene");
        return NULL;
    }
    Array a[8];
    memset(a, 0, sizeof a);
    int failed = take(o[0], &a[0], "origins", FLOAT64, 0, -1, 3);
    Py_ssize_t n = failed ? 0 : rows_of(&a[0]);
    failed = failed || take(o[1], &a[1], "directions", FLOAT64, 0, n, 3);
    failed = failed || take(o[2], &a[2], "offset", FLOAT64, 0, 3, 0);
    failed = failed || take(o[3], &a[3], "vertices", FLOAT64, 0, -1, 3);
    failed = failed || take(o[4], &a[4], "faces", INT64, 0, -1, 3);
    Py_ssize_t m = failed ? 0 : rows_of(&a[4]);
    failed = failed || take(o[5], &a[5], "owner", INT64, 0, m, 0);
    failed = failed || take(o[6], &a[6], "index", INT64, 1, n, 0);
    failed = failed || take(o[7], &a[7], "distance", FLOAT64, 1, n, 0);
    if (failed) {
        release(a, 8);
        return NULL;
    }
    FirstHits job = {
        .intersect = (Intersect16)(uintptr_t)intersect,
        .scene = (void *)(uintptr_t)scene,
        .origins = a[0].view.buf,
        .directions = a[1].view.buf,
        .offset = a[2].view.buf,
        .vertices = a[3].view.buf,
        .faces = a[4].view.buf,
        .owner = a[5].view.buf,
        .scale = scale,
        .min_distance = min_distance,
        .index = a[6].view.buf,
        .distance = a[7].view.buf,
        .count = n,
    };
    Py_BEGIN_ALLOW_THREADS
    first_hits_run(&job);
    Py_END_ALLOW_THREADS
    release(a, 8);
    Py_RETURN_NONE;
}

/* ---- in_view ---------------------------------------------------------------------------- */

typedef struct {
    const double *eyes, *rotations, *tan2, *ranges, *points;
    const int64_t *sizes;
    double vertical_tan2;
    Py_ssize_t queries;
    double *vectors, *lengths;
    int64_t *kept;
} InView;

/* Below 90 degrees an angle test needs no angle: atan2(|b|, a) <= h is a > 0 and
 * b^2 <= a^2 tan^2 h (the vertical one, from the horizontal plane, likewise). */
static Py_ssize_t in_view_run(const InView *job) {
    Py_ssize_t point = 0, kept = 0;
    for (Py_ssize_t q = 0; q < job->queries; q++) {
        const double *eye = job->eyes + 3 * q, *r = job->rotations + 9 * q;
        double tan2 = job->tan2[q], range = job->ranges[q];
        for (int64_t k = 0; k < job->sizes[q]; k++, point++) {
            const double *p = job->points + 3 * point;
            double v[3] = {p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]};
            double length = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            /* the vector in the head's frame (x along the gaze): v @ rotation */
            double x = v[0] * r[0] + v[1] * r[3] + v[2] * r[6];
            double y = v[0] * r[1] + v[1] * r[4] + v[2] * r[7];
            double z = v[0] * r[2] + v[1] * r[5] + v[2] * r[8];
            double xx = x * x, yy = y * y;
            /* without branches: every point written at the next free row, which only a
             * point in view keeps */
            int inside = (x > 0) & (yy <= xx * tan2) &
                         (z * z <= (xx + yy) * job->vertical_tan2) & (length <= range) &
                         (length > 0);
            double *row = job->vectors + 3 * kept;
            row[0] = v[0];
            row[1] = v[1];
            row[2] = v[2];
            job->lengths[kept] = length;
            job->kept[kept] = point;
            kept += inside;
        }
    }
    return kept;
}

static PyObject *in_view(PyObject *self, PyObject *args) {
    (void)self;
    double vertical_tan2;
    PyObject *o[9];
    if (!PyArg_ParseTuple(args, "OOOOdOOOOO", &o[0], &o[1], &o[2], &o[3], &vertical_tan2, &o[4],
                          &o[5], &o[6], &o[7], &o[8])) {
        return NULL;
    }
    Array a[9];
    memset(a, 0, sizeof a);
    int failed = take(o[0], &a[0], "eyes", FLOAT64, 0, -1, 3);
    Py_ssize_t q = failed ? 0 : rows_of(&a[0]);
    failed = failed || take(o[1], &a[1], "rotations", FLOAT64, 0, 3 * q, 3);
    failed = failed || take(o[2], &a[2], "tan2", FLOAT64, 0, q, 0);
    failed = failed || take(o[3], &a[3], "ranges", FLOAT64, 0, q, 0);
    failed = failed || take(o[4], &a[4], "sizes", INT64, 0, q, 0);
    failed = failed || take(o[5], &a[5], "points", FLOAT64, 0, -1, 3);
    Py_ssize_t n = failed ? 0 : rows_of(&a[5]);
    failed = failed || take(o[6], &a[6], "vectors", FLOAT64, 1, n, 3);
    failed = failed || take(o[7], &a[7], "lengths", FLOAT64, 1, n, 0);
    failed = failed || take(o[8], &a[8], "kept", INT64, 1, n, 0);
    if (!failed) {
        const int64_t *sizes = a[4].view.buf;
        Py_ssize_t total = 0;
        for (Py_ssize_t k = 0; k < q; k++) {
            if (sizes[k] < 0) total = -1 - n;
            if (total >= 0) total += sizes[k];
        }
        if (total != n) {
            PyErr_Format(PyExc_ValueError, "sizes: they add up to %zd points, not the %zd given",
                         total, n);
            failed = 1;
        }
    }
    if (failed) {
        release(a, 9);
        return NULL;
    }
    InView job = {
        .eyes = a[0].view.buf,
        .rotations = a[1].view.buf,
        .tan2 = a[2].view.buf,
        .ranges = a[3].view.buf,
        .vertical_tan2 = vertical_tan2,
        .sizes = a[4].view.buf,
        .points = a[5].view.buf,
        .queries = q,
        .vectors = a[6].view.buf,
        .lengths = a[7].view.buf,
        .kept = a[8].view.buf,
    };
    Py_ssize_t kept;
    Py_BEGIN_ALLOW_THREADS
    kept = in_view_run(&job);
    Py_END_ALLOW_THREADS
    release(a, 9);
    return PyLong_FromSsize_t(kept);
}

/* ---- module ------------------------------------------------------------------------------- */

static PyMethodDef methods[] = {
    {"first_hits", first_hits, METH_VARARGS,
     "first_hits(intersect, scene, origins, directions, offset, scale, vertices, faces, owner, "
     "min_distance, index, distance): each ray's first mesh (index, -1: none) and "
     "distance (inf: none), written into index and distance."},
    {"in_view", in_view, METH_VARARGS,
     "in_view(eyes, rotations, tan2, ranges, vertical_tan2, sizes, points, vectors, lengths, "
     "kept) -> count: of each query's points, those in its field of view and range (their "
     "vectors from the eye, lengths, indices), written to the first count rows."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "geometry._sight_kernels",
    "Compiled kernels of the sight-ray path (see geometry.sight_kernels).", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__sight_kernels(void) { return PyModule_Create(&module); }
