/* Grid Dijkstra, field walks and the bounded counterfactual re-search, on the cost array.
 *
 * The C engine of affordnav.planning (see docs/planner.md). It computes exactly what the
 * pure-Python/scipy engine (planning/pyengine.py) computes, on the same flat float64 cost
 * array `costs[y * width + x]`: the cost of *entering* a cell, +inf = impassable, every
 * finite cost > 0. Moves are 4- or 8-connected; a diagonal step costs sqrt(2) times the
 * entered cell's cost and may not cut a corner past an impassable cell.
 *
 * - dijkstra(costs, width, source, connectivity, reverse, out, target) fills `out` with the
 *   cost from `source` to every cell (reverse = 0), or from every cell to `source`, the cell's
 *   own cost excluded (reverse = 1; an impassable cell gets the cost of its cheapest first
 *   step). With target >= 0 a forward search stops once the target is settled.
 * - walk(dist, costs, width, source, end, connectivity, reverse) reads a route off a field.
 * - search(...) / search_path(...) evaluate hypothetical cost decreases by the bounded
 *   decrease-only re-search of docs/counterfactual.md ("Method search"), proved exact there.
 * - evaluate_many(problems, connectivity) does fields, C0 and search for many small maps in
 *   one call; route_costs(problems, connectivity) one plain start-goal search per map;
 *   replan_many(problems, connectivity) evaluate_many's problems by one plain search per
 *   rebuilt map (the independent oracle's brute force).
 *
 * No weight is ever formed differently from the Python engine: an orthogonal step weighs
 * cost(v), a diagonal one cost(v) * sqrt(2), and a label is label(u) + weight.
 * The module uses only the buffer protocol (no numpy headers); it holds the GIL throughout.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifndef AFFORDNAV_KERNEL_SOURCE
#define AFFORDNAV_KERNEL_SOURCE "unknown"
#endif

typedef struct {
    int dx, dy, diag;
} Move;

/* ordered by flat offset dy * width + dx, as planning.grid.steps() */
static const Move MOVES4[4] = {{0, -1, 0}, {-1, 0, 0}, {1, 0, 0}, {0, 1, 0}};
static const Move MOVES8[8] = {{-1, -1, 1}, {0, -1, 0}, {1, -1, 1}, {-1, 0, 0},
                               {1, 0, 0},   {-1, 1, 1}, {0, 1, 0},  {1, 1, 1}};

static double SQRT2; /* sqrt(2.0), set at module init: the same double as math.sqrt(2.0) */

/* ------------------------------------------------------------------ argument helpers */

static int get_doubles(PyObject *obj, Py_buffer *view, Py_ssize_t n, int writable,
                       const char *name) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) return -1;
    const char *fmt = view->format ? view->format : "B";
    if (*fmt == '<' || *fmt == '=' || *fmt == '@') fmt++;
    if (view->itemsize != 8 || strcmp(fmt, "d") != 0) {
        PyErr_Format(PyExc_TypeError, "%s must be a float64 buffer", name);
        PyBuffer_Release(view);
        return -1;
    }
    if (n >= 0 && view->len / 8 != n) {
        PyErr_Format(PyExc_ValueError, "%s holds %zd values, expected %zd", name,
                     view->len / 8, n);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static int get_index(PyObject *obj, Py_ssize_t *out) {
    Py_ssize_t v = PyNumber_AsSsize_t(obj, PyExc_OverflowError);
    if (v == -1 && PyErr_Occurred()) return -1;
    *out = v;
    return 0;
}

static int check_grid(Py_ssize_t n, Py_ssize_t width, int conn) {
    if (width <= 0 || n <= 0 || n % width != 0) {
        PyErr_SetString(PyExc_ValueError, "the cost buffer is not a width-by-height grid");
        return -1;
    }
    if (n > INT32_MAX) {
        PyErr_SetString(PyExc_ValueError, "grid too large for the kernel");
        return -1;
    }
    if (conn != 4 && conn != 8) {
        PyErr_SetString(PyExc_ValueError, "connectivity must be 4 or 8");
        return -1;
    }
    return 0;
}

static int check_node(Py_ssize_t v, Py_ssize_t n, const char *name) {
    if (v < 0 || v >= n) {
        PyErr_Format(PyExc_ValueError, "%s index %zd lies outside the grid", name, v);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ lazy 4-ary heap */
/* (key, node) slots, keys inline; a node is pushed again whenever its label drops and the
 * stale slots are skipped when popped. Measured against an indexed heap with decrease-key
 * (binary and 4-ary, keys inline or not) this was the fastest on every map tried
 * (docs/planner.md), and it needs no per-cell position array: the heap holds the frontier
 * (plus stale slots), not the map. */

typedef struct {
    double key;
    int32_t node;
} Slot;

typedef struct {
    Slot *slot;
    Py_ssize_t size, cap;
} Heap;

#define ARITY 4

static inline int lheap_push(Heap *h, double k, int32_t v) {
    if (h->size == h->cap) {
        Py_ssize_t cap = h->cap * 2;
        Slot *g = (Slot *)realloc(h->slot, (size_t)cap * sizeof(Slot));
        if (!g) return -1;
        h->slot = g;
        h->cap = cap;
    }
    Py_ssize_t i = h->size++;
    while (i > 0) {
        Py_ssize_t p = (i - 1) / ARITY;
        if (h->slot[p].key <= k) break;
        h->slot[i] = h->slot[p];
        i = p;
    }
    h->slot[i].key = k;
    h->slot[i].node = v;
    return 0;
}

static inline Slot lheap_pop(Heap *h) {
    Slot top = h->slot[0];
    h->size--;
    if (h->size > 0) {
        Slot last = h->slot[h->size];
        Py_ssize_t i = 0;
        for (;;) {
            Py_ssize_t c = i * ARITY + 1;
            if (c >= h->size) break;
            Py_ssize_t end = c + ARITY < h->size ? c + ARITY : h->size;
            Py_ssize_t best = c;
            double bk = h->slot[c].key;
            for (Py_ssize_t j = c + 1; j < end; j++) {
                if (h->slot[j].key < bk) {
                    bk = h->slot[j].key;
                    best = j;
                }
            }
            if (bk >= last.key) break;
            h->slot[i] = h->slot[best];
            i = best;
        }
        h->slot[i] = last;
    }
    return top;
}

/* ------------------------------------------------------------------ Dijkstra */

/* Returns 0, or -1 with MemoryError set. */
static int run_dijkstra(const double *costs, Py_ssize_t n, Py_ssize_t width, Py_ssize_t source,
                        int conn, int reverse, double *dist, Py_ssize_t target) {
    const Move *moves = conn == 8 ? MOVES8 : MOVES4;
    const Py_ssize_t height = n / width;
    for (Py_ssize_t i = 0; i < n; i++) dist[i] = INFINITY;
    Heap h;
    h.cap = 1024;
    h.size = 0;
    h.slot = (Slot *)malloc((size_t)h.cap * sizeof(Slot));
    if (!h.slot) {
        PyErr_NoMemory();
        return -1;
    }
    dist[source] = 0.0;
    lheap_push(&h, 0.0, (int32_t)source);
    while (h.size > 0) {
        Slot e = lheap_pop(&h);
        const int32_t v = e.node;
        const double d = e.key;
        if (d > dist[v]) continue;
        if (v == target) break;
        const Py_ssize_t y = v / width, x = v - y * width;
        if (!reverse) {
            /* edges v -> t into passable t, weight f * cost(t) */
            for (int k = 0; k < conn; k++) {
                const Py_ssize_t tx = x + moves[k].dx, ty = y + moves[k].dy;
                if (tx < 0 || tx >= width || ty < 0 || ty >= height) continue;
                const Py_ssize_t t = ty * width + tx;
                const double ct = costs[t];
                if (ct == INFINITY) continue;
                double wgt = ct;
                if (moves[k].diag) {
                    if (costs[y * width + tx] == INFINITY || costs[ty * width + x] == INFINITY)
                        continue;
                    wgt = ct * SQRT2;
                }
                const double nd = d + wgt;
                if (nd < dist[t]) {
                    dist[t] = nd;
                    if (lheap_push(&h, nd, (int32_t)t) < 0) goto oom;
                }
            }
        } else {
            /* edges u -> v into v (popped), weight f * cost(v); v must be passable */
            const double cv = costs[v];
            if (cv == INFINITY) continue;
            for (int k = 0; k < conn; k++) {
                const Py_ssize_t ux = x - moves[k].dx, uy = y - moves[k].dy;
                if (ux < 0 || ux >= width || uy < 0 || uy >= height) continue;
                const Py_ssize_t u = uy * width + ux;
                double wgt = cv;
                if (moves[k].diag) {
                    /* the move u -> v passes (v.x, u.y) and (u.x, v.y) */
                    if (costs[uy * width + x] == INFINITY || costs[y * width + ux] == INFINITY)
                        continue;
                    wgt = cv * SQRT2;
                }
                const double nd = d + wgt;
                if (nd < dist[u]) {
                    dist[u] = nd;
                    /* an impassable cell can only start a route: label it, never expand */
                    if (costs[u] != INFINITY && lheap_push(&h, nd, (int32_t)u) < 0) goto oom;
                }
            }
        }
    }
    free(h.slot);
    return 0;
oom:
    free(h.slot);
    PyErr_NoMemory();
    return -1;
}

static PyObject *py_dijkstra(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError,
                        "dijkstra(costs, width, source, connectivity, reverse, out, target)");
        return NULL;
    }
    Py_ssize_t width, source, conn, target;
    int reverse;
    if (get_index(args[1], &width) < 0 || get_index(args[2], &source) < 0 ||
        get_index(args[3], &conn) < 0 || get_index(args[6], &target) < 0)
        return NULL;
    if ((reverse = PyObject_IsTrue(args[4])) < 0) return NULL;
    Py_buffer cb, ob;
    if (get_doubles(args[0], &cb, -1, 0, "costs") < 0) return NULL;
    Py_ssize_t n = cb.len / 8;
    PyObject *result = NULL;
    if (check_grid(n, width, (int)conn) < 0 || check_node(source, n, "source") < 0) goto done_c;
    if (target >= n) {
        PyErr_SetString(PyExc_ValueError, "target lies outside the grid");
        goto done_c;
    }
    if (get_doubles(args[5], &ob, n, 1, "out") < 0) goto done_c;
    if (run_dijkstra((const double *)cb.buf, n, width, source, (int)conn, reverse,
                     (double *)ob.buf, reverse ? -1 : target) == 0) {
        result = Py_None;
        Py_INCREF(result);
    }
    PyBuffer_Release(&ob);
done_c:
    PyBuffer_Release(&cb);
    return result;
}

/* fields(costs, width, start, goal, connectivity, d_s, d_g): both distance fields */
static PyObject *py_fields(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError,
                        "fields(costs, width, start, goal, connectivity, d_s, d_g)");
        return NULL;
    }
    Py_ssize_t width, start, goal, conn;
    if (get_index(args[1], &width) < 0 || get_index(args[2], &start) < 0 ||
        get_index(args[3], &goal) < 0 || get_index(args[4], &conn) < 0)
        return NULL;
    Py_buffer cb, sb, gb;
    if (get_doubles(args[0], &cb, -1, 0, "costs") < 0) return NULL;
    Py_ssize_t n = cb.len / 8;
    PyObject *result = NULL;
    if (check_grid(n, width, (int)conn) < 0 || check_node(start, n, "start") < 0 ||
        check_node(goal, n, "goal") < 0)
        goto done_c;
    if (get_doubles(args[5], &sb, n, 1, "d_s") < 0) goto done_c;
    if (get_doubles(args[6], &gb, n, 1, "d_g") < 0) goto done_s;
    if (run_dijkstra((const double *)cb.buf, n, width, start, (int)conn, 0, (double *)sb.buf,
                     -1) == 0 &&
        run_dijkstra((const double *)cb.buf, n, width, goal, (int)conn, 1, (double *)gb.buf,
                     -1) == 0) {
        result = Py_None;
        Py_INCREF(result);
    }
    PyBuffer_Release(&gb);
done_s:
    PyBuffer_Release(&sb);
done_c:
    PyBuffer_Release(&cb);
    return result;
}

/* ------------------------------------------------------------------ walking a field */

/* One step back along a forward field: a predecessor u of v (a legal move u -> v) with
 * dist[u] + w(u -> v) == dist[v] and dist[u] < dist[v]; -1 if none. */
static Py_ssize_t step_back(const double *dist, const double *costs, Py_ssize_t width,
                            Py_ssize_t height, int conn, Py_ssize_t v) {
    const Move *moves = conn == 8 ? MOVES8 : MOVES4;
    const Py_ssize_t y = v / width, x = v - y * width;
    const double cv = costs[v], dv = dist[v];
    for (int k = 0; k < conn; k++) {
        const Py_ssize_t ux = x - moves[k].dx, uy = y - moves[k].dy;
        if (ux < 0 || ux >= width || uy < 0 || uy >= height) continue;
        const Py_ssize_t u = uy * width + ux;
        double wgt = cv;
        if (moves[k].diag) {
            if (costs[uy * width + x] == INFINITY || costs[y * width + ux] == INFINITY) continue;
            wgt = cv * SQRT2;
        }
        const double du = dist[u];
        if (du < dv && du + wgt == dv) return u;
    }
    return -1;
}

/* One step forward along a to-target field: a legal move v -> t with
 * to[t] + w(v -> t) == to[v] and to[t] < to[v]; -1 if none. */
static Py_ssize_t step_on(const double *to, const double *costs, Py_ssize_t width,
                          Py_ssize_t height, int conn, Py_ssize_t v) {
    const Move *moves = conn == 8 ? MOVES8 : MOVES4;
    const Py_ssize_t y = v / width, x = v - y * width;
    const double dv = to[v];
    for (int k = 0; k < conn; k++) {
        const Py_ssize_t tx = x + moves[k].dx, ty = y + moves[k].dy;
        if (tx < 0 || tx >= width || ty < 0 || ty >= height) continue;
        const Py_ssize_t t = ty * width + tx;
        const double ct = costs[t];
        if (ct == INFINITY) continue;
        double wgt = ct;
        if (moves[k].diag) {
            if (costs[y * width + tx] == INFINITY || costs[ty * width + x] == INFINITY) continue;
            wgt = ct * SQRT2;
        }
        const double dt = to[t];
        if (dt < dv && wgt + dt == dv) return t;
    }
    return -1;
}

/* A cell as the (x, y) tuple Python uses. */
static PyObject *cell_of(Py_ssize_t v, Py_ssize_t width) {
    const Py_ssize_t y = v / width;
    return Py_BuildValue("(nn)", v - y * width, y);
}

/* Append the cells from `from` back to the field's source (excluded) to `list`, nearest
 * first; returns 0, 1 if the walk got stuck (labels absorbed a weight), -1 on error. */
static int walk_back_into(PyObject *list, const double *dist, const double *costs,
                          Py_ssize_t n, Py_ssize_t width, int conn, Py_ssize_t source,
                          Py_ssize_t from) {
    Py_ssize_t v = from, steps = 0;
    while (v != source) {
        PyObject *item = cell_of(v, width);
        if (!item || PyList_Append(list, item) < 0) {
            Py_XDECREF(item);
            return -1;
        }
        Py_DECREF(item);
        v = step_back(dist, costs, width, n / width, conn, v);
        if (v < 0 || ++steps > n) return 1;
    }
    return 0;
}

/* Append the cells after `from` up to the target (included) along a to-target field. */
static int walk_on_into(PyObject *list, const double *to, const double *costs, Py_ssize_t n,
                        Py_ssize_t width, int conn, Py_ssize_t target, Py_ssize_t from) {
    Py_ssize_t v = from, steps = 0;
    while (v != target) {
        v = step_on(to, costs, width, n / width, conn, v);
        if (v < 0 || ++steps > n) return 1;
        PyObject *item = cell_of(v, width);
        if (!item || PyList_Append(list, item) < 0) {
            Py_XDECREF(item);
            return -1;
        }
        Py_DECREF(item);
    }
    return 0;
}

static int reverse_list(PyObject *list) { return PyList_Reverse(list); }

/* walk(dist, costs, width, source, end, connectivity, reverse) -> list | None
 * reverse = 0: `dist` is from `source`; the route source ... end.
 * reverse = 1: `dist` is to `source`; the route end ... source.
 * The route as (x, y) cells; [] when `end` is unreachable; None if the field cannot be
 * walked (labels that absorbed a weight). */
static PyObject *py_walk(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError,
                        "walk(dist, costs, width, source, end, connectivity, reverse)");
        return NULL;
    }
    Py_ssize_t width, source, end, conn;
    int reverse;
    if (get_index(args[2], &width) < 0 || get_index(args[3], &source) < 0 ||
        get_index(args[4], &end) < 0 || get_index(args[5], &conn) < 0)
        return NULL;
    if ((reverse = PyObject_IsTrue(args[6])) < 0) return NULL;
    Py_buffer db, cb;
    if (get_doubles(args[1], &cb, -1, 0, "costs") < 0) return NULL;
    Py_ssize_t n = cb.len / 8;
    PyObject *list = NULL;
    if (check_grid(n, width, (int)conn) < 0 || check_node(source, n, "source") < 0 ||
        check_node(end, n, "end") < 0)
        goto done_c;
    if (get_doubles(args[0], &db, n, 0, "dist") < 0) goto done_c;
    const double *dist = (const double *)db.buf, *costs = (const double *)cb.buf;
    list = PyList_New(0);
    if (!list) goto done_d;
    if (dist[end] == INFINITY) goto done_d;
    int rc;
    if (!reverse) {
        rc = walk_back_into(list, dist, costs, n, width, (int)conn, source, end);
        if (rc == 0) {
            PyObject *item = cell_of(source, width);
            if (!item || PyList_Append(list, item) < 0) rc = -1;
            Py_XDECREF(item);
        }
        if (rc == 0 && reverse_list(list) < 0) rc = -1;
    } else {
        PyObject *item = cell_of(end, width);
        rc = (!item || PyList_Append(list, item) < 0) ? -1 : 0;
        Py_XDECREF(item);
        if (rc == 0) rc = walk_on_into(list, dist, costs, n, width, (int)conn, source, end);
    }
    if (rc != 0) {
        Py_CLEAR(list);
        if (rc == 1) {
            list = Py_None;
            Py_INCREF(list);
        }
    }
done_d:
    PyBuffer_Release(&db);
done_c:
    PyBuffer_Release(&cb);
    return list;
}

/* ------------------------------------------------------------------ re-search */
/* The bounded decrease-only re-search of planning/research.py, over sparse overlays:
 * per-cell arrays with a stamp (the change being evaluated) so that nothing is reset
 * between changes and only touched pages of the calloc'ed arrays become resident. */

typedef struct {
    double key, d;
    int32_t v;
} Entry;

typedef struct {
    /* read-only inputs */
    const double *costs, *d_s, *d_g;
    Py_ssize_t n, width, height, start;
    int conn;
    double min_cost;
    /* overlays */
    double *label, *cost;
    int32_t *lstamp, *cstamp, *hstamp, *parent;
    int32_t stamp;
    /* heads of the current change and the heuristic's exits */
    int32_t *heads;
    Py_ssize_t nheads, cap_heads;
    double *ex_x, *ex_y, *ex_d;
    Py_ssize_t nexits;
    int boxed;
    double bx0, bx1, by0, by1, bfloor, cmin;
    /* lazy binary heap of (key, d, v), ordered as Python tuples */
    Entry *heap;
    Py_ssize_t hsize, hcap;
    /* the node whose label gave the best bound (-1: none) */
    Py_ssize_t meet;
} Search;

static void search_free(Search *s) {
    free(s->label);
    free(s->cost);
    free(s->lstamp);
    free(s->cstamp);
    free(s->hstamp);
    free(s->parent);
    free(s->heads);
    free(s->ex_x);
    free(s->ex_y);
    free(s->ex_d);
    free(s->heap);
}

static int search_init(Search *s, const double *costs, const double *d_s, const double *d_g,
                       Py_ssize_t n, Py_ssize_t width, Py_ssize_t start, int conn,
                       double min_cost) {
    memset(s, 0, sizeof(*s));
    s->costs = costs;
    s->d_s = d_s;
    s->d_g = d_g;
    s->n = n;
    s->width = width;
    s->height = n / width;
    s->start = start;
    s->conn = conn;
    s->min_cost = min_cost;
    s->label = (double *)malloc((size_t)n * sizeof(double));
    s->cost = (double *)malloc((size_t)n * sizeof(double));
    s->lstamp = (int32_t *)calloc((size_t)n, sizeof(int32_t));
    s->cstamp = (int32_t *)calloc((size_t)n, sizeof(int32_t));
    s->hstamp = (int32_t *)calloc((size_t)n, sizeof(int32_t));
    s->parent = (int32_t *)malloc((size_t)n * sizeof(int32_t));
    s->hcap = 64;
    s->heap = (Entry *)malloc((size_t)s->hcap * sizeof(Entry));
    if (!s->label || !s->cost || !s->lstamp || !s->cstamp || !s->hstamp || !s->parent || !s->heap) {
        search_free(s);
        PyErr_NoMemory();
        return -1;
    }
    return 0;
}

static inline double cost_of(const Search *s, Py_ssize_t i) {
    return s->cstamp[i] == s->stamp ? s->cost[i] : s->costs[i];
}

static inline double label_of(const Search *s, Py_ssize_t i) {
    return s->lstamp[i] == s->stamp ? s->label[i] : s->d_s[i];
}

static inline int entry_less(const Entry *a, const Entry *b) {
    if (a->key != b->key) return a->key < b->key;
    if (a->d != b->d) return a->d < b->d;
    return a->v < b->v;
}

static int heap_push(Search *s, double key, double d, int32_t v) {
    if (s->hsize == s->hcap) {
        Py_ssize_t cap = s->hcap * 2;
        Entry *grown = (Entry *)realloc(s->heap, (size_t)cap * sizeof(Entry));
        if (!grown) {
            PyErr_NoMemory();
            return -1;
        }
        s->heap = grown;
        s->hcap = cap;
    }
    Entry e = {key, d, v};
    Py_ssize_t i = s->hsize++;
    while (i > 0) {
        Py_ssize_t p = (i - 1) / 2;
        if (!entry_less(&e, &s->heap[p])) break;
        s->heap[i] = s->heap[p];
        i = p;
    }
    s->heap[i] = e;
    return 0;
}

static Entry heap_pop_entry(Search *s) {
    Entry top = s->heap[0];
    Entry last = s->heap[--s->hsize];
    Py_ssize_t i = 0;
    for (;;) {
        Py_ssize_t c = 2 * i + 1;
        if (c >= s->hsize) break;
        if (c + 1 < s->hsize && entry_less(&s->heap[c + 1], &s->heap[c])) c++;
        if (!entry_less(&s->heap[c], &last)) break;
        s->heap[i] = s->heap[c];
        i = c;
    }
    if (s->hsize > 0) s->heap[i] = last;
    return top;
}

static int add_head(Search *s, int32_t v) {
    if (s->nheads == s->cap_heads) {
        Py_ssize_t cap = s->cap_heads ? s->cap_heads * 2 : 32;
        int32_t *h = (int32_t *)realloc(s->heads, (size_t)cap * sizeof(int32_t));
        double *a = (double *)realloc(s->ex_x, (size_t)cap * sizeof(double));
        if (a) s->ex_x = a;
        double *b = a ? (double *)realloc(s->ex_y, (size_t)cap * sizeof(double)) : NULL;
        if (b) s->ex_y = b;
        double *c = b ? (double *)realloc(s->ex_d, (size_t)cap * sizeof(double)) : NULL;
        if (c) s->ex_d = c;
        if (h) s->heads = h;
        if (!h || !a || !b || !c) {
            PyErr_NoMemory();
            return -1;
        }
        s->cap_heads = cap;
    }
    s->heads[s->nheads++] = v;
    return 0;
}

/* h(v): a lower bound on the changed map's cost from v to the goal */
static inline double heuristic(const Search *s, Py_ssize_t v) {
    const Py_ssize_t y = v / s->width, x = v - y * s->width;
    double best = s->d_g[v];
    if (s->boxed) {
        double ex = s->bx0 - x;
        if (ex < 0) ex = 0;
        if (x - s->bx1 > ex) ex = x - s->bx1;
        double ey = s->by0 - y;
        if (ey < 0) ey = 0;
        if (y - s->by1 > ey) ey = y - s->by1;
        double far = s->conn == 8 ? (ex > ey ? ex : ey) : ex + ey;
        double bound = s->cmin * far + s->bfloor;
        return bound < best ? bound : best;
    }
    for (Py_ssize_t i = 0; i < s->nexits; i++) {
        double ex = fabs((double)x - s->ex_x[i]), ey = fabs((double)y - s->ex_y[i]);
        double bound = s->cmin * (s->conn == 8 ? (ex > ey ? ex : ey) : ex + ey) + s->ex_d[i];
        if (bound < best) best = bound;
    }
    return best;
}

/* improve(v, d, from): keep a strictly lower label, offer its bound, queue it */
static inline int improve(Search *s, Py_ssize_t v, double d, Py_ssize_t from, double *best) {
    if (d >= label_of(s, v)) return 0;
    s->label[v] = d;
    s->lstamp[v] = s->stamp;
    s->parent[v] = (int32_t)from;
    const double bound = d + s->d_g[v];
    if (bound < *best) {
        *best = bound;
        s->meet = v;
    }
    const double key = d + heuristic(s, v);
    if (key < *best) return heap_push(s, key, d, (int32_t)v);
    return 0;
}

/* The exact changed route cost for the footprint cells[0..m) lowered to newc[0..m)
 * (only strictly lowering cells, as footprints() gives them); `best` is the cost of some
 * route on the changed map. Returns 0 and updates *best, or -1 with an exception. */
static int search_one(Search *s, const int32_t *cells, const double *newc, Py_ssize_t m,
                      double *best) {
    const Move *moves = s->conn == 8 ? MOVES8 : MOVES4;
    const Py_ssize_t w = s->width, hgt = s->height;
    s->stamp++;
    s->nheads = 0;
    s->hsize = 0;
    s->meet = -1;
    double cmin = s->min_cost;
    for (Py_ssize_t i = 0; i < m; i++) {
        s->cost[cells[i]] = newc[i];
        s->cstamp[cells[i]] = s->stamp;
        if (newc[i] < cmin) cmin = newc[i];
    }
    /* heads: the footprint, and on 8-connected grids the N4 of every opened cell */
    for (Py_ssize_t i = 0; i < m; i++) {
        if (add_head(s, cells[i]) < 0) return -1;
    }
    if (s->conn == 8) {
        for (Py_ssize_t i = 0; i < m; i++) {
            if (s->costs[cells[i]] != INFINITY) continue;
            const Py_ssize_t y = cells[i] / w, x = cells[i] - y * w;
            const Py_ssize_t nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
            for (int k = 0; k < 4; k++) {
                if (nb[k][0] < 0 || nb[k][0] >= w || nb[k][1] < 0 || nb[k][1] >= hgt) continue;
                if (add_head(s, (int32_t)(nb[k][1] * w + nb[k][0])) < 0) return -1;
            }
        }
    }
    /* keep passable heads, each once */
    Py_ssize_t kept = 0;
    for (Py_ssize_t i = 0; i < s->nheads; i++) {
        const int32_t v = s->heads[i];
        if (cost_of(s, v) == INFINITY || s->hstamp[v] == s->stamp) continue;
        s->hstamp[v] = s->stamp;
        s->heads[kept++] = v;
    }
    s->nheads = kept;
    /* the heuristic */
    s->cmin = cmin;
    s->nexits = 0;
    for (Py_ssize_t i = 0; i < s->nheads; i++) {
        const int32_t v = s->heads[i];
        if (s->d_g[v] == INFINITY) continue;
        const Py_ssize_t y = v / w, x = v - y * w;
        s->ex_x[s->nexits] = (double)x;
        s->ex_y[s->nexits] = (double)y;
        s->ex_d[s->nexits] = s->d_g[v];
        s->nexits++;
    }
    s->boxed = s->nexits > 24;
    if (s->boxed) {
        s->bx0 = s->bx1 = s->ex_x[0];
        s->by0 = s->by1 = s->ex_y[0];
        s->bfloor = s->ex_d[0];
        for (Py_ssize_t i = 1; i < s->nexits; i++) {
            if (s->ex_x[i] < s->bx0) s->bx0 = s->ex_x[i];
            if (s->ex_x[i] > s->bx1) s->bx1 = s->ex_x[i];
            if (s->ex_y[i] < s->by0) s->by0 = s->ex_y[i];
            if (s->ex_y[i] > s->by1) s->by1 = s->ex_y[i];
            if (s->ex_d[i] < s->bfloor) s->bfloor = s->ex_d[i];
        }
    }
    /* the start's label is 0 and it is never re-entered */
    s->label[s->start] = 0.0;
    s->lstamp[s->start] = s->stamp;
    s->parent[s->start] = -1;
    /* seeds: every changed edge u -> v into a head, from d_s(u) */
    for (Py_ssize_t i = 0; i < s->nheads; i++) {
        const int32_t v = s->heads[i];
        const double cv = cost_of(s, v);
        const Py_ssize_t y = v / w, x = v - y * w;
        for (int k = 0; k < s->conn; k++) {
            const Py_ssize_t ux = x - moves[k].dx, uy = y - moves[k].dy;
            if (ux < 0 || ux >= w || uy < 0 || uy >= hgt) continue;
            double wgt = cv;
            if (moves[k].diag) {
                if (cost_of(s, y * w + ux) == INFINITY || cost_of(s, uy * w + x) == INFINITY)
                    continue;
                wgt = cv * SQRT2;
            }
            const double du = s->d_s[uy * w + ux];
            if (du < INFINITY && improve(s, v, du + wgt, uy * w + ux, best) < 0) return -1;
        }
    }
    /* decreases propagate best first while the key is below the best bound */
    while (s->hsize > 0) {
        const Entry e = heap_pop_entry(s);
        if (e.key >= *best) break;
        if (e.d > s->label[e.v]) continue;
        const Py_ssize_t y = e.v / w, x = e.v - y * w;
        for (int k = 0; k < s->conn; k++) {
            const Py_ssize_t tx = x + moves[k].dx, ty = y + moves[k].dy;
            if (tx < 0 || tx >= w || ty < 0 || ty >= hgt) continue;
            const Py_ssize_t t = ty * w + tx;
            const double ct = cost_of(s, t);
            if (ct == INFINITY) continue;
            double wgt = ct;
            if (moves[k].diag) {
                if (cost_of(s, y * w + tx) == INFINITY || cost_of(s, ty * w + x) == INFINITY)
                    continue;
                wgt = ct * SQRT2;
            }
            if (improve(s, t, e.d + wgt, e.v, best) < 0) return -1;
        }
    }
    return 0;
}

/* Read a change (cells, new_costs) into flat cells and costs, validated like
 * planning.change.footprints; keeps only cells whose cost strictly drops.
 * Returns the number kept, or -1 with ValueError/TypeError set. */
static Py_ssize_t read_change(PyObject *change, const double *costs, Py_ssize_t width,
                              Py_ssize_t height, int32_t **cells, double **newc,
                              Py_ssize_t *cap, int *opens, int validate_only) {
    PyObject *pair = PySequence_Fast(change, "a change must be a (cells, new_costs) pair");
    if (!pair) return -1;
    Py_ssize_t kept = -1;
    PyObject *cs = NULL, *vs = NULL;
    if (PySequence_Fast_GET_SIZE(pair) != 2) {
        PyErr_SetString(PyExc_TypeError, "a change must be a (cells, new_costs) pair");
        goto out;
    }
    cs = PySequence_Fast(PySequence_Fast_GET_ITEM(pair, 0), "cells must be a sequence");
    if (!cs) goto out;
    vs = PySequence_Fast(PySequence_Fast_GET_ITEM(pair, 1), "new costs must be a sequence");
    if (!vs) goto out;
    const Py_ssize_t m = PySequence_Fast_GET_SIZE(cs);
    if (PySequence_Fast_GET_SIZE(vs) != m) {
        PyErr_SetString(PyExc_ValueError, "a change needs exactly one new cost per cell");
        goto out;
    }
    if (m > *cap) {
        int32_t *c2 = (int32_t *)realloc(*cells, (size_t)m * sizeof(int32_t));
        if (c2) *cells = c2;
        double *n2 = (double *)realloc(*newc, (size_t)m * sizeof(double));
        if (n2) *newc = n2;
        if (!c2 || !n2) {
            PyErr_NoMemory();
            goto out;
        }
        *cap = m;
    }
    kept = 0;
    *opens = 0;
    for (Py_ssize_t i = 0; i < m; i++) {
        PyObject *cell = PySequence_Fast_GET_ITEM(cs, i);
        if (!PyTuple_Check(cell) || PyTuple_GET_SIZE(cell) != 2) {
            PyErr_SetString(PyExc_TypeError, "a cell must be an (x, y) tuple");
            kept = -1;
            goto out;
        }
        Py_ssize_t x, y;
        if (get_index(PyTuple_GET_ITEM(cell, 0), &x) < 0 ||
            get_index(PyTuple_GET_ITEM(cell, 1), &y) < 0) {
            kept = -1;
            goto out;
        }
        if (x < 0 || x >= width || y < 0 || y >= height) {
            PyErr_Format(PyExc_ValueError, "cell (%zd, %zd) lies outside the %zdx%zd map", x, y,
                         width, height);
            kept = -1;
            goto out;
        }
        const double nv = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(vs, i));
        if (nv == -1.0 && PyErr_Occurred()) {
            kept = -1;
            goto out;
        }
        const Py_ssize_t idx = y * width + x;
        const double old = costs[idx];
        if (nv > old) {
            PyErr_Format(PyExc_ValueError,
                         "a change may only lower costs; it raises the cost of cell (%zd, %zd)",
                         x, y);
            kept = -1;
            goto out;
        }
        if (!(nv > 0.0)) { /* NaN, 0 and negatives (Change rejects them too) */
            PyErr_SetString(PyExc_ValueError, "new costs must be > 0 (inf = impassable)");
            kept = -1;
            goto out;
        }
        if (!validate_only && nv < old) {
            (*cells)[kept] = (int32_t)idx;
            (*newc)[kept] = nv;
            if (old == INFINITY) *opens = 1;
            kept++;
        }
    }
out:
    Py_XDECREF(cs);
    Py_XDECREF(vs);
    Py_DECREF(pair);
    return kept;
}

/* search(costs, d_s, d_g, width, start, connectivity, min_cost, changes, best, out) -> bytes
 * `changes`: a sequence of (cells, new_costs); `best`: the baseline cost C0 (a route on every
 * changed map); out[k] = the exact cost with change k. Every change is validated before any
 * is evaluated. Returns one byte per change: b'n' (noop: nothing lowered) or b's'. */
static PyObject *py_search(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 10) {
        PyErr_SetString(PyExc_TypeError,
                        "search(costs, d_s, d_g, width, start, connectivity, min_cost, changes, "
                        "best, out)");
        return NULL;
    }
    Py_ssize_t width, start, conn;
    if (get_index(args[3], &width) < 0 || get_index(args[4], &start) < 0 ||
        get_index(args[5], &conn) < 0)
        return NULL;
    const double min_cost = PyFloat_AsDouble(args[6]);
    if (min_cost == -1.0 && PyErr_Occurred()) return NULL;
    const double c0 = PyFloat_AsDouble(args[8]);
    if (c0 == -1.0 && PyErr_Occurred()) return NULL;
    PyObject *seq = PySequence_Fast(args[7], "changes must be a sequence");
    if (!seq) return NULL;
    const Py_ssize_t count = PySequence_Fast_GET_SIZE(seq);
    PyObject *result = NULL;
    Py_buffer cb, sb, gb, ob;
    int have_c = 0, have_s = 0, have_g = 0, have_o = 0;
    int32_t *cells = NULL;
    double *newc = NULL;
    Py_ssize_t cap = 0;
    Search s;
    int have_search = 0;
    if (get_doubles(args[0], &cb, -1, 0, "costs") < 0) goto done;
    have_c = 1;
    const Py_ssize_t n = cb.len / 8;
    if (check_grid(n, width, (int)conn) < 0 || check_node(start, n, "start") < 0) goto done;
    if (get_doubles(args[1], &sb, n, 0, "d_s") < 0) goto done;
    have_s = 1;
    if (get_doubles(args[2], &gb, n, 0, "d_g") < 0) goto done;
    have_g = 1;
    if (get_doubles(args[9], &ob, count, 1, "out") < 0) goto done;
    have_o = 1;
    const double *costs = (const double *)cb.buf;
    const Py_ssize_t height = n / width;
    int opens;
    for (Py_ssize_t k = 0; k < count; k++) { /* validate everything first */
        if (read_change(PySequence_Fast_GET_ITEM(seq, k), costs, width, height, &cells, &newc,
                        &cap, &opens, 1) < 0)
            goto done;
    }
    result = PyBytes_FromStringAndSize(NULL, count);
    if (!result) goto done;
    char *kinds = PyBytes_AS_STRING(result);
    double *out = (double *)ob.buf;
    for (Py_ssize_t k = 0; k < count; k++) {
        Py_ssize_t m = read_change(PySequence_Fast_GET_ITEM(seq, k), costs, width, height,
                                   &cells, &newc, &cap, &opens, 0);
        if (m < 0) {
            Py_CLEAR(result);
            goto done;
        }
        double best = c0;
        if (m == 0) {
            kinds[k] = 'n';
        } else {
            if (!have_search) {
                if (search_init(&s, costs, (const double *)sb.buf, (const double *)gb.buf, n,
                                width, start, (int)conn, min_cost) < 0) {
                    Py_CLEAR(result);
                    goto done;
                }
                have_search = 1;
            }
            if (search_one(&s, cells, newc, m, &best) < 0) {
                Py_CLEAR(result);
                goto done;
            }
            kinds[k] = 's';
        }
        out[k] = best;
    }
done:
    if (have_search) search_free(&s);
    free(cells);
    free(newc);
    if (have_o) PyBuffer_Release(&ob);
    if (have_g) PyBuffer_Release(&gb);
    if (have_s) PyBuffer_Release(&sb);
    if (have_c) PyBuffer_Release(&cb);
    Py_DECREF(seq);
    return result;
}

/* search_path(costs, d_s, d_g, width, start, goal, connectivity, min_cost, change, best)
 * -> (cost, route | None): the changed route's cost and (x, y) cells, start first,
 * or None for the route when no cell of the change gives a route cheaper than `best` (the
 * caller's own route then stays optimal) or the labels cannot be walked. */
static PyObject *py_search_path(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 10) {
        PyErr_SetString(PyExc_TypeError,
                        "search_path(costs, d_s, d_g, width, start, goal, connectivity, "
                        "min_cost, change, best)");
        return NULL;
    }
    Py_ssize_t width, start, goal, conn;
    if (get_index(args[3], &width) < 0 || get_index(args[4], &start) < 0 ||
        get_index(args[5], &goal) < 0 || get_index(args[6], &conn) < 0)
        return NULL;
    const double min_cost = PyFloat_AsDouble(args[7]);
    if (min_cost == -1.0 && PyErr_Occurred()) return NULL;
    double best = PyFloat_AsDouble(args[9]);
    if (best == -1.0 && PyErr_Occurred()) return NULL;
    PyObject *result = NULL, *route = NULL;
    Py_buffer cb, sb, gb;
    int have_c = 0, have_s = 0, have_g = 0, have_search = 0;
    int32_t *cells = NULL;
    double *newc = NULL;
    Py_ssize_t cap = 0;
    Search s;
    if (get_doubles(args[0], &cb, -1, 0, "costs") < 0) goto done;
    have_c = 1;
    const Py_ssize_t n = cb.len / 8;
    if (check_grid(n, width, (int)conn) < 0 || check_node(start, n, "start") < 0 ||
        check_node(goal, n, "goal") < 0)
        goto done;
    if (get_doubles(args[1], &sb, n, 0, "d_s") < 0) goto done;
    have_s = 1;
    if (get_doubles(args[2], &gb, n, 0, "d_g") < 0) goto done;
    have_g = 1;
    const double *costs = (const double *)cb.buf;
    const double *d_s = (const double *)sb.buf, *d_g = (const double *)gb.buf;
    int opens;
    Py_ssize_t m = read_change(args[8], costs, width, n / width, &cells, &newc, &cap, &opens, 0);
    if (m < 0) goto done;
    if (m > 0) {
        if (search_init(&s, costs, d_s, d_g, n, width, start, (int)conn, min_cost) < 0)
            goto done;
        have_search = 1;
        if (search_one(&s, cells, newc, m, &best) < 0) goto done;
    }
    if (m == 0 || s.meet < 0) {
        route = Py_None;
        Py_INCREF(route);
    } else {
        /* prefix: improved labels back through their parents, then the original d_s field;
         * suffix: the original d_g field from the meeting cell to the goal */
        route = PyList_New(0);
        if (!route) goto done;
        Py_ssize_t v = s.meet, steps = 0;
        int rc = 0;
        while (rc == 0 && v != start && s.lstamp[v] == s.stamp) {
            PyObject *item = cell_of(v, width);
            if (!item || PyList_Append(route, item) < 0) rc = -1;
            Py_XDECREF(item);
            v = s.parent[v];
            if (++steps > n) rc = 1;
        }
        if (rc == 0 && v != start) rc = walk_back_into(route, d_s, costs, n, width, (int)conn,
                                                       start, v);
        if (rc == 0) {
            PyObject *item = cell_of(start, width);
            if (!item || PyList_Append(route, item) < 0) rc = -1;
            Py_XDECREF(item);
        }
        if (rc == 0 && reverse_list(route) < 0) rc = -1;
        if (rc == 0) rc = walk_on_into(route, d_g, costs, n, width, (int)conn, goal, s.meet);
        if (rc != 0) {
            Py_CLEAR(route);
            if (rc < 0) goto done;
            route = Py_None;
            Py_INCREF(route);
        }
    }
    result = Py_BuildValue("(dN)", best, route);
    route = NULL;
done:
    Py_XDECREF(route);
    if (have_search) search_free(&s);
    free(cells);
    free(newc);
    if (have_g) PyBuffer_Release(&gb);
    if (have_s) PyBuffer_Release(&sb);
    if (have_c) PyBuffer_Release(&cb);
    return result;
}

/* ------------------------------------------------------------------ many small maps */

/* Parse an (x, y) cell of a width-by-height map into its flat index. */
static int read_cell(PyObject *cell, Py_ssize_t width, Py_ssize_t height, Py_ssize_t *out) {
    if (!PyTuple_Check(cell) || PyTuple_GET_SIZE(cell) != 2) {
        PyErr_SetString(PyExc_TypeError, "a cell must be an (x, y) tuple");
        return -1;
    }
    Py_ssize_t x, y;
    if (get_index(PyTuple_GET_ITEM(cell, 0), &x) < 0 ||
        get_index(PyTuple_GET_ITEM(cell, 1), &y) < 0)
        return -1;
    if (x < 0 || x >= width || y < 0 || y >= height) {
        PyErr_Format(PyExc_ValueError, "cell (%zd, %zd) lies outside the %zdx%zd map", x, y,
                     width, height);
        return -1;
    }
    *out = y * width + x;
    return 0;
}

/* Get a problem's 2-D float64 cost map and check it like planning.grid.as_cost_array
 * (non-empty, no NaN, every cost > 0); sets *min_cost to its cheapest cost. */
static int read_cost_map(PyObject *obj, Py_buffer *view, int conn, double *min_cost) {
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return -1;
    const char *fmt = view->format ? view->format : "B";
    if (*fmt == '<' || *fmt == '=' || *fmt == '@') fmt++;
    if (view->itemsize != 8 || strcmp(fmt, "d") != 0 || view->ndim != 2 || view->len == 0) {
        PyErr_SetString(PyExc_ValueError,
                        "a cost map must be a non-empty two-dimensional float64 array");
        PyBuffer_Release(view);
        return -1;
    }
    const Py_ssize_t n = view->shape[0] * view->shape[1];
    if (check_grid(n, view->shape[1], conn) < 0) {
        PyBuffer_Release(view);
        return -1;
    }
    const double *costs = (const double *)view->buf;
    double low = INFINITY;
    for (Py_ssize_t i = 0; i < n; i++) {
        const double c = costs[i];
        if (!(c > 0.0)) {
            PyErr_SetString(PyExc_ValueError, c != c ? "a cost map may not hold NaN"
                                                     : "costs must be > 0 (inf = impassable)");
            PyBuffer_Release(view);
            return -1;
        }
        if (c < low) low = c;
    }
    *min_cost = low;
    return 0;
}

/* One problem of evaluate_many: returns a new (c0, [cost, ...]) tuple or NULL. */
/* One problem of evaluate_many / replan_many, read: (costs, start, goal, changes). */
typedef struct {
    PyObject *items, *changes;
    Py_buffer cb;
    int have_c;
    const double *costs;
    Py_ssize_t width, height, n, start, goal, count;
    double min_cost;
} Problem;

/* Read ``problem`` into ``p`` (0), or set an exception (-1); close_problem releases what
 * was read either way. */
static int open_problem(PyObject *problem, int conn, Problem *p) {
    p->changes = NULL;
    p->have_c = 0;
    p->items = PySequence_Fast(problem, "a problem is (costs, start, goal, changes)");
    if (!p->items) return -1;
    if (PySequence_Fast_GET_SIZE(p->items) != 4) {
        PyErr_SetString(PyExc_TypeError, "a problem is (costs, start, goal, changes)");
        return -1;
    }
    if (read_cost_map(PySequence_Fast_GET_ITEM(p->items, 0), &p->cb, conn, &p->min_cost) < 0)
        return -1;
    p->have_c = 1;
    p->height = p->cb.shape[0];
    p->width = p->cb.shape[1];
    p->n = p->height * p->width;
    p->costs = (const double *)p->cb.buf;
    if (read_cell(PySequence_Fast_GET_ITEM(p->items, 1), p->width, p->height, &p->start) < 0 ||
        read_cell(PySequence_Fast_GET_ITEM(p->items, 2), p->width, p->height, &p->goal) < 0)
        return -1;
    p->changes = PySequence_Fast(PySequence_Fast_GET_ITEM(p->items, 3),
                                 "changes must be a sequence");
    if (!p->changes) return -1;
    p->count = PySequence_Fast_GET_SIZE(p->changes);
    return 0;
}

static void close_problem(Problem *p) {
    Py_XDECREF(p->changes);
    if (p->have_c) PyBuffer_Release(&p->cb);
    Py_XDECREF(p->items);
}

/* tuple[k] = float(v) (0), or -1 with the exception set. */
static int set_float_item(PyObject *tuple, Py_ssize_t k, double v) {
    PyObject *f = PyFloat_FromDouble(v);
    if (!f) return -1;
    PyTuple_SET_ITEM(tuple, k, f);
    return 0;
}

/* A problem's answer, (c0, costs): takes the reference to *costs (NULL after), NULL on error. */
static PyObject *c0_and_costs(double c0, PyObject **costs) {
    PyObject *result = Py_BuildValue("(dN)", c0, *costs);
    *costs = NULL;  /* "N" stole it, also on failure */
    return result;
}

/* The shared scratch buffer grown to ``size`` doubles (0), or MemoryError (-1). */
static int grow_scratch(double **scratch, Py_ssize_t *cap, Py_ssize_t size) {
    if (size <= *cap) return 0;
    double *grown = (double *)realloc(*scratch, (size_t)size * sizeof(double));
    if (!grown) {
        PyErr_NoMemory();
        return -1;
    }
    *scratch = grown;
    *cap = size;
    return 0;
}

static PyObject *evaluate_one(PyObject *problem, int conn, double **scratch, Py_ssize_t *cap) {
    PyObject *result = NULL, *costs_out = NULL;
    int have_search = 0;
    int32_t *cells = NULL;
    double *newc = NULL;
    Py_ssize_t ccap = 0;
    Search s;
    Problem p;
    if (open_problem(problem, conn, &p) < 0) goto done;
    const Py_ssize_t height = p.height, width = p.width, n = p.n, start = p.start, goal = p.goal;
    const Py_ssize_t count = p.count;
    const double *costs = p.costs, min_cost = p.min_cost;
    PyObject *changes = p.changes;
    int opens;
    for (Py_ssize_t k = 0; k < count; k++) { /* validate everything first */
        if (read_change(PySequence_Fast_GET_ITEM(changes, k), costs, width, height, &cells,
                        &newc, &ccap, &opens, 1) < 0)
            goto done;
    }
    if (grow_scratch(scratch, cap, 2 * n) < 0) goto done;
    double *d_s = *scratch, *d_g = *scratch + n;
    if (run_dijkstra(costs, n, width, start, conn, 0, d_s, -1) < 0 ||
        run_dijkstra(costs, n, width, goal, conn, 1, d_g, -1) < 0)
        goto done;
    const double c0 = d_s[goal];
    costs_out = PyTuple_New(count);
    if (!costs_out) goto done;
    for (Py_ssize_t k = 0; k < count; k++) {
        Py_ssize_t m = read_change(PySequence_Fast_GET_ITEM(changes, k), costs, width, height,
                                   &cells, &newc, &ccap, &opens, 0);
        if (m < 0) goto done;
        double best = c0;
        if (m > 0) {
            if (!have_search) {
                if (search_init(&s, costs, d_s, d_g, n, width, start, conn, min_cost) < 0)
                    goto done;
                have_search = 1;
            }
            if (search_one(&s, cells, newc, m, &best) < 0) goto done;
        }
        if (set_float_item(costs_out, k, best) < 0) goto done;
    }
    result = c0_and_costs(c0, &costs_out);
done:
    Py_XDECREF(costs_out);
    if (have_search) search_free(&s);
    free(cells);
    free(newc);
    close_problem(&p);
    return result;
}

/* evaluate_many(problems, connectivity) -> [(c0, (cost, ...)), ...]
 * Each problem is (costs, start, goal, changes): a 2-D float64 C-contiguous cost map, two
 * (x, y) cells and a sequence of (cells, new_costs) changes. Per problem: both distance
 * fields, C0 and every change's exact cost, as evaluate() gives them, with no Python in
 * between (the paper benchmark's thousands of 15 x 15 maps). */
typedef PyObject *(*problem_fn)(PyObject *, int, double **, Py_ssize_t *);

/* The shared body of evaluate_many and replan_many: check (problems, connectivity), answer
 * each problem with ``one``, sharing one scratch buffer across the problems. */
static PyObject *many_problems(PyObject *const *args, Py_ssize_t nargs, const char *usage,
                               problem_fn one_problem) {
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, usage);
        return NULL;
    }
    Py_ssize_t conn;
    if (get_index(args[1], &conn) < 0) return NULL;
    if (conn != 4 && conn != 8) {
        PyErr_SetString(PyExc_ValueError, "connectivity must be 4 or 8");
        return NULL;
    }
    PyObject *seq = PySequence_Fast(args[0], "problems must be a sequence");
    if (!seq) return NULL;
    const Py_ssize_t count = PySequence_Fast_GET_SIZE(seq);
    PyObject *out = PyList_New(count);
    double *scratch = NULL;
    Py_ssize_t cap = 0;
    for (Py_ssize_t i = 0; out && i < count; i++) {
        PyObject *one = one_problem(PySequence_Fast_GET_ITEM(seq, i), (int)conn, &scratch, &cap);
        if (!one) {
            Py_CLEAR(out);
            break;
        }
        PyList_SET_ITEM(out, i, one);
    }
    free(scratch);
    Py_DECREF(seq);
    return out;
}

static PyObject *py_evaluate_many(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    return many_problems(args, nargs, "evaluate_many(problems, connectivity)", evaluate_one);
}

/* route_costs(problems, connectivity) -> [cost, ...]
 * Each problem is (costs, start, goal): the cheapest route cost, by a plain forward Dijkstra
 * that stops at the goal (no fields, no re-search: what an independent oracle replans). */
static PyObject *py_route_costs(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "route_costs(problems, connectivity)");
        return NULL;
    }
    Py_ssize_t conn;
    if (get_index(args[1], &conn) < 0) return NULL;
    if (conn != 4 && conn != 8) {
        PyErr_SetString(PyExc_ValueError, "connectivity must be 4 or 8");
        return NULL;
    }
    PyObject *seq = PySequence_Fast(args[0], "problems must be a sequence");
    if (!seq) return NULL;
    const Py_ssize_t count = PySequence_Fast_GET_SIZE(seq);
    PyObject *out = PyList_New(count);
    double *dist = NULL;
    Py_ssize_t cap = 0;
    for (Py_ssize_t i = 0; out && i < count; i++) {
        PyObject *items = PySequence_Fast(PySequence_Fast_GET_ITEM(seq, i),
                                          "a problem is (costs, start, goal)");
        if (!items) {
            Py_CLEAR(out);
            break;
        }
        Py_buffer cb;
        double min_cost, cost = 0.0;
        int ok = PySequence_Fast_GET_SIZE(items) == 3;
        if (!ok) PyErr_SetString(PyExc_TypeError, "a problem is (costs, start, goal)");
        if (ok && read_cost_map(PySequence_Fast_GET_ITEM(items, 0), &cb, (int)conn,
                                &min_cost) < 0)
            ok = 0;
        else if (ok) {
            const Py_ssize_t height = cb.shape[0], width = cb.shape[1], n = height * width;
            Py_ssize_t start, goal;
            if (read_cell(PySequence_Fast_GET_ITEM(items, 1), width, height, &start) < 0 ||
                read_cell(PySequence_Fast_GET_ITEM(items, 2), width, height, &goal) < 0) {
                ok = 0;
            } else {
                if (n > cap) {
                    double *grown = (double *)realloc(dist, (size_t)n * sizeof(double));
                    if (!grown) {
                        PyErr_NoMemory();
                        ok = 0;
                    } else {
                        dist = grown;
                        cap = n;
                    }
                }
                if (ok && run_dijkstra((const double *)cb.buf, n, width, start, (int)conn, 0,
                                       dist, goal) < 0)
                    ok = 0;
                if (ok) cost = dist[goal];
            }
            PyBuffer_Release(&cb);
        }
        Py_DECREF(items);
        PyObject *f = ok ? PyFloat_FromDouble(cost) : NULL;
        if (!f) {
            Py_CLEAR(out);
            break;
        }
        PyList_SET_ITEM(out, i, f);
    }
    free(dist);
    Py_DECREF(seq);
    return out;
}

/* One problem of replan_many: returns a new (c0, (cost, ...)) tuple or NULL. */
static PyObject *replan_one(PyObject *problem, int conn, double **scratch, Py_ssize_t *cap) {
    PyObject *result = NULL, *costs_out = NULL;
    Problem p;
    if (open_problem(problem, conn, &p) < 0) goto done;
    const Py_ssize_t height = p.height, width = p.width, n = p.n, start = p.start, goal = p.goal;
    const Py_ssize_t count = p.count;
    const double *costs = p.costs;
    PyObject *changes = p.changes;
    if (grow_scratch(scratch, cap, 2 * n) < 0) goto done;
    double *dist = *scratch, *map = *scratch + n;
    if (run_dijkstra(costs, n, width, start, conn, 0, dist, goal) < 0) goto done;
    const double c0 = dist[goal];
    costs_out = PyTuple_New(count);
    if (!costs_out) goto done;
    memcpy(map, costs, (size_t)n * sizeof(double));
    for (Py_ssize_t k = 0; k < count; k++) {
        PyObject *pair = PySequence_Fast(PySequence_Fast_GET_ITEM(changes, k),
                                         "a change must be a (cells, new_costs) pair");
        if (!pair) goto done;
        PyObject *cs = NULL, *vs = NULL;
        Py_ssize_t m = -1, i = 0;
        int ok = PySequence_Fast_GET_SIZE(pair) == 2;
        if (!ok) PyErr_SetString(PyExc_TypeError, "a change must be a (cells, new_costs) pair");
        if (ok) cs = PySequence_Fast(PySequence_Fast_GET_ITEM(pair, 0), "cells must be a sequence");
        if (cs) vs = PySequence_Fast(PySequence_Fast_GET_ITEM(pair, 1),
                                     "new costs must be a sequence");
        if (vs) {
            m = PySequence_Fast_GET_SIZE(cs);
            if (PySequence_Fast_GET_SIZE(vs) != m) {
                PyErr_SetString(PyExc_ValueError, "a change needs exactly one new cost per cell");
                m = -1;
            }
        }
        /* the rebuilt map: the given one with the change's cells at their new costs */
        for (; m >= 0 && i < m; i++) {
            Py_ssize_t v;
            if (read_cell(PySequence_Fast_GET_ITEM(cs, i), width, height, &v) < 0) break;
            const double c = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(vs, i));
            if (c == -1.0 && PyErr_Occurred()) break;
            if (!(c > 0.0)) {
                PyErr_SetString(PyExc_ValueError, c != c ? "a cost map may not hold NaN"
                                                         : "costs must be > 0 (inf = impassable)");
                break;
            }
            map[v] = c;
        }
        int failed = m < 0 || i < m;
        double cost = 0.0;
        if (!failed && run_dijkstra(map, n, width, start, conn, 0, dist, goal) < 0) failed = 1;
        if (!failed) cost = dist[goal];
        /* restore the cells written (a failed change may have written some) */
        for (Py_ssize_t j = 0; j < i; j++) {
            Py_ssize_t v;
            if (read_cell(PySequence_Fast_GET_ITEM(cs, j), width, height, &v) == 0) map[v] = costs[v];
        }
        Py_XDECREF(vs);
        Py_XDECREF(cs);
        Py_DECREF(pair);
        if (failed) goto done;
        if (set_float_item(costs_out, k, cost) < 0) goto done;
    }
    result = c0_and_costs(c0, &costs_out);
done:
    Py_XDECREF(costs_out);
    close_problem(&p);
    return result;
}

/* replan_many(problems, connectivity) -> [(c0, (cost, ...)), ...]
 * The problems of evaluate_many, (costs, start, goal, changes), answered by brute force: per
 * problem a plain forward Dijkstra from start that stops at goal on the map as given (c0),
 * then, per change, the same search on the map rebuilt with the change's cells at their new
 * costs (any cost > 0, raised or lowered). No fields, nothing carried from one search to the
 * next: what an independent oracle replans, without a Python map per change. */
static PyObject *py_replan_many(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    (void)self;
    return many_problems(args, nargs, "replan_many(problems, connectivity)", replan_one);
}

/* ------------------------------------------------------------------ module */

static PyMethodDef METHODS[] = {
    {"dijkstra", (PyCFunction)(void (*)(void))py_dijkstra, METH_FASTCALL,
     "dijkstra(costs, width, source, connectivity, reverse, out, target)"},
    {"fields", (PyCFunction)(void (*)(void))py_fields, METH_FASTCALL,
     "fields(costs, width, start, goal, connectivity, d_s, d_g)"},
    {"walk", (PyCFunction)(void (*)(void))py_walk, METH_FASTCALL,
     "walk(dist, costs, width, source, end, connectivity, reverse) -> list | None"},
    {"search", (PyCFunction)(void (*)(void))py_search, METH_FASTCALL,
     "search(costs, d_s, d_g, width, start, connectivity, min_cost, changes, best, out)"},
    {"search_path", (PyCFunction)(void (*)(void))py_search_path, METH_FASTCALL,
     "search_path(costs, d_s, d_g, width, start, goal, connectivity, min_cost, change, best)"},
    {"evaluate_many", (PyCFunction)(void (*)(void))py_evaluate_many, METH_FASTCALL,
     "evaluate_many(problems, connectivity) -> [(c0, (cost, ...)), ...]"},
    {"route_costs", (PyCFunction)(void (*)(void))py_route_costs, METH_FASTCALL,
     "route_costs(problems, connectivity) -> [cost, ...]"},
    {"replan_many", (PyCFunction)(void (*)(void))py_replan_many, METH_FASTCALL,
     "replan_many(problems, connectivity) -> [(c0, (cost, ...)), ...]"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef MODULE = {
    PyModuleDef_HEAD_INIT, "_kernel",
    "The C engine of affordnav.planning (docs/planner.md).", -1, METHODS, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__kernel(void) {
    SQRT2 = sqrt(2.0);
    PyObject *m = PyModule_Create(&MODULE);
    if (!m) return NULL;
    if (PyModule_AddStringConstant(m, "SOURCE_SHA256", AFFORDNAV_KERNEL_SOURCE) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
