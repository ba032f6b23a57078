// The Phong-like lobe integral S = integral L max(0, R.w)^s dw over n.w >= 0
// from a rectangle light. Twins: src/shading/area_phong.rs
// (phong_paper_trinomial, phong_paper_stable, phong_exact) and
// src/shading/moments.rs (solid_angle, polygon_moment). Each returns the
// mean kernel g: S = radiance * area * g.

// Van Oosterom and Strackee (1983) per fan triangle, triple product from
// edge vectors.
float solid_angle(Poly3 q) {
    float omega = 0.0;
    for (int i = 1; i + 1 < q.n; i++) {
        vec3 a = q.v[0];
        vec3 b = q.v[i];
        vec3 c = q.v[i + 1];
        float num = dot(a, cross(b - a, c - a));
        float la = length(a);
        float lb = length(b);
        float lc = length(c);
        float den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
        omega += 2.0 * atan(num, den);
    }
    return abs(omega);
}

// Arvo (1995), "Applications of irradiance tensors...", section 5:
// tau_m = [(m-1) tau_(m-2) - sum_k (u.nu_k) E_(k,m-1)] / (m+1) with the
// per-edge recurrence E_(k,j) = (j-1)/j c^2 E_(k,j-2) - [g^(j-1) g' |_0^theta]/j.
// Without the f64 twin's running bound and quadrature fallback.
float polygon_moment(Poly3 q, vec3 u, int m) {
    float theta[MAX_POLY];
    float u_nu[MAX_POLY];
    float ga[MAX_POLY];
    float dga[MAX_POLY];
    float gb[MAX_POLY];
    float dgb[MAX_POLY];
    float c2[MAX_POLY];
    float tau1 = 0.0;
    for (int k = 0; k < q.n; k++) {
        vec3 a = q.v[k];
        vec3 b = q.v[(k + 1 == q.n) ? 0 : k + 1];
        vec3 cr = cross(a, b - a);
        float sl = length(cr);
        theta[k] = 0.0;
        u_nu[k] = 0.0;
        ga[k] = 0.0;
        dga[k] = 0.0;
        gb[k] = 0.0;
        dgb[k] = 0.0;
        c2[k] = 0.0;
        if (sl == 0.0) {
            continue;
        }
        vec3 nu = cr / sl;
        vec3 wa = normalize(a);
        vec3 wb = normalize(b);
        theta[k] = atan(sl, dot(a, b));
        u_nu[k] = dot(u, nu);
        ga[k] = dot(u, wa);
        dga[k] = dot(u, cross(nu, wa));
        gb[k] = dot(u, wb);
        dgb[k] = dot(u, cross(nu, wb));
        c2[k] = ga[k] * ga[k] + dga[k] * dga[k];
        tau1 -= theta[k] * u_nu[k];
    }
    tau1 *= 0.5;
    if (m == 1) {
        return tau1;
    }
    float omega = solid_angle(q);
    if (m == 0) {
        return omega;
    }
    bool odd = (m % 2) == 1;
    float e[MAX_POLY];
    float pa[MAX_POLY];
    float pb[MAX_POLY];
    for (int k = 0; k < q.n; k++) {
        if (odd) {
            e[k] = (ga[k] * dga[k] - gb[k] * dgb[k]) * 0.5 + c2[k] * theta[k] * 0.5;
            pa[k] = ga[k] * ga[k] * ga[k];
            pb[k] = gb[k] * gb[k] * gb[k];
        } else {
            e[k] = dga[k] - dgb[k];
            pa[k] = ga[k] * ga[k];
            pb[k] = gb[k] * gb[k];
        }
    }
    float tau = odd ? tau1 : omega;
    int mm = odd ? 1 : 0;
    while (mm < m) {
        float s = 0.0;
        for (int k = 0; k < q.n; k++) {
            s += u_nu[k] * e[k];
        }
        tau = (float(mm + 1) * tau - s) / float(mm + 3);
        mm += 2;
        if (mm >= m) {
            break;
        }
        float j = float(mm + 1);
        for (int k = 0; k < q.n; k++) {
            float term = pa[k] * dga[k] - pb[k] * dgb[k];
            e[k] = term / j + (j - 1.0) / j * c2[k] * e[k];
            pa[k] = pa[k] * ga[k] * ga[k];
            pb[k] = pb[k] * gb[k] * gb[k];
        }
    }
    return tau;
}

// Exact lobe integral: the light clipped to n.x >= 0 and R.x >= 0, then
// tau_s (integer s).
float phong_exact(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, int s) {
    vec3 nl = normalize(cross(e1, e2));
    float h = dot(nl, p - corner);
    if (!(h > 0.0)) {
        return 0.0;
    }
    Poly3 q = clip_plane(light_polygon(corner, e1, e2, p), n);
    q = clip_plane(q, r);
    if (q.n == 0) {
        return 0.0;
    }
    return max(polygon_moment(q, r, s), 0.0) / length(cross(e1, e2));
}

// The paper's model (section 3): the unit square clipped to z_R/d >= 0 and
// z_n >= 0; returns the polygon and h/d^3 in pre (0 when nothing is lit).
PolyUv paper_setup(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, bool mean_model, out float pre) {
    pre = 0.0;
    PolyUv empty;
    empty.n = 0;
    vec3 nl = normalize(cross(e1, e2));
    float h = dot(nl, p - corner);
    if (!(h > 0.0)) {
        return empty;
    }
    float d2 = distance_sq(corner, e1, e2, p, mean_model);
    float d = sqrt(d2);
    vec3 rel = corner - p;
    PolyUv q = clip_unit_square(vec3(dot(r, rel), dot(r, e1), dot(r, e2)) / d, vec3(dot(n, rel), dot(n, e1), dot(n, e2)));
    pre = h / (d2 * d);
    return q;
}

// The paper's own evaluation: trinomial expansion of l^s per fan triangle,
// 2|T|/((s+1)(s+2)) sum_a C(s+2,a) la^a sum_(b+c=s-a) (lb-la)^b (lc-la)^c.
float phong_paper_trinomial(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, int s, bool mean_model) {
    float pre;
    PolyUv q = paper_setup(corner, e1, e2, p, n, r, mean_model, pre);
    float sf = float(s);
    float total = 0.0;
    for (int t = 1; t + 1 < q.n; t++) {
        float area2 = abs(uv_double_area(q.v[0], q.v[t], q.v[t + 1]));
        float la = q.v[0].z;
        float db = q.v[t].z - la;
        float dc = q.v[t + 1].z - la;
        float sum = 0.0;
        float binom = 1.0;
        float la_pow = 1.0;
        for (int a = 0; a <= s; a++) {
            int j = s - a;
            float inner = 0.0;
            float db_pow = 1.0;
            for (int b = 0; b <= j; b++) {
                inner += db_pow * powi_(dc, j - b);
                db_pow *= db;
            }
            sum += binom * la_pow * inner;
            binom = binom * float(s + 2 - a) / float(a + 1);
            la_pow *= la;
        }
        total += area2 * sum / ((sf + 1.0) * (sf + 2.0));
    }
    return max(pre * total, 0.0);
}

// "No value" for a logarithm (the integral is 0); GLSL constants cannot be
// infinite.
const float NO_LOG = -3.0e38;

// f[1, 1 - delta] of x^m: (1 - (1 - delta)^m)/delta without cancellation.
float first_dd_unit(float m, float delta) {
    if (delta == 0.0) {
        return m;
    }
    return -expm1_(m * log1p_(-delta)) / delta;
}

// f[1, beta, gamma] of x^m (1 >= beta >= gamma >= 0): Taylor series about
// the mean node where m sigma <= 1, else the difference quotient.
float second_dd_unit(float m, float beta, float d_ab, float sigma, float d_bc) {
    if (m * sigma <= 1.0) {
        float shift = (d_ab + sigma) / 3.0;
        float xm = 1.0 - shift;
        vec3 dv = vec3(shift, shift - d_ab, shift - sigma);
        float coef = m * (m - 1.0) * 0.5 * pow(xm, m - 2.0);
        float h3 = 1.0;
        float h2 = 1.0;
        float p3 = 1.0;
        float sum = coef;
        float dmax = max(abs(dv.x), max(abs(dv.y), abs(dv.z)));
        float dpow = 1.0;
        for (int k = 0; k < 80; k++) {
            p3 *= dv.z;
            h2 = dv.y * h2 + p3;
            h3 = dv.x * h3 + h2;
            float kf = float(k);
            coef = coef * (m - kf - 2.0) / ((kf + 3.0) * xm);
            sum += coef * h3;
            dpow *= dmax;
            float next_bound = abs(coef * dpow * dmax) * (kf + 4.0) * (kf + 5.0) * 0.5;
            if (next_bound <= 1.1920929e-7 * abs(sum) * 0.01 || coef == 0.0) {
                break;
            }
        }
        return sum;
    }
    float f1b = first_dd_unit(m, d_ab);
    float fbg = beta == 0.0 ? 0.0 : pow(beta, m - 1.0) * first_dd_unit(m, d_bc);
    return (f1b - fbg) / sigma;
}

// ln of integral_T l^s dA by Hermite-Genocchi (2|T| f[la,lb,lc]/((s+1)(s+2)),
// f = x^(s+2)), scaled by the largest value; -inf when it is 0.
float ln_triangle_power_integral(float area2, vec3 vals, float s) {
    vec3 v = max(vals, vec3(0.0));
    // Sort descending.
    float a = max(v.x, max(v.y, v.z));
    float c = min(v.x, min(v.y, v.z));
    float b = v.x + v.y + v.z - a - c;
    if (s == 0.0) {
        return area2 > 0.0 ? log(area2 * 0.5) : NO_LOG;
    }
    if (!(a > 0.0)) {
        return NO_LOG;
    }
    float m = s + 2.0;
    float d_ab = (a - b) / a;
    float sigma = (a - c) / a;
    float d_bc = b > 0.0 ? (b - c) / b : 1.0;
    float dd = second_dd_unit(m, b / a, d_ab, sigma, d_bc);
    float rest = area2 * dd / ((s + 1.0) * m);
    return rest > 0.0 ? s * log(a) + log(rest) : NO_LOG;
}

// The paper's model evaluated stably for real s: per-triangle logarithms,
// combined as exp(L_max) sum exp(L_T - L_max) with the prefactor h/d^3.
float phong_paper_stable(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, float s, bool mean_model) {
    float pre;
    PolyUv q = paper_setup(corner, e1, e2, p, n, r, mean_model, pre);
    float logs[MAX_POLY];
    int count = 0;
    float lmax = NO_LOG;
    for (int t = 1; t + 1 < q.n; t++) {
        float area2 = abs(uv_double_area(q.v[0], q.v[t], q.v[t + 1]));
        float l = ln_triangle_power_integral(area2, vec3(q.v[0].z, q.v[t].z, q.v[t + 1].z), s);
        if (l > NO_LOG) {
            logs[count] = l;
            count += 1;
            lmax = max(lmax, l);
        }
    }
    if (count == 0 || !(pre > 0.0)) {
        return 0.0;
    }
    float sum = 0.0;
    for (int i = 0; i < count; i++) {
        sum += exp(logs[i] - lmax);
    }
    return exp(log(pre) + lmax + log(sum));
}
