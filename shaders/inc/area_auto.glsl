// Error budgets for rectangle lights (docs/math.md section 15): per light
// and point, the cheapest form whose a priori relative error bound is at
// most the budget. Twins: src/shading/error_bounds.rs (lambert_paper_bound,
// point_bound, phong_point_bound, lambert_auto, phong_auto).
#include "inc/common.glsl"
#include "inc/area_lambert.glsl"
#include "inc/area_phong.glsl"

// The budget 1e-AREA_EPS as a literal.
#if AREA_EPS == 1
const float AREA_BUDGET = 1e-1;
#elif AREA_EPS == 2
const float AREA_BUDGET = 1e-2;
#elif AREA_EPS == 3
const float AREA_BUDGET = 1e-3;
#elif AREA_EPS == 4
const float AREA_BUDGET = 1e-4;
#elif AREA_EPS == 5
const float AREA_BUDGET = 1e-5;
#else
const float AREA_BUDGET = 1e-6;
#endif

// "No bound".
const float AUTO_UNBOUNDED = 1e30;

// Half the light's longer diagonal.
float auto_rho(vec3 e1, vec3 e2) {
    return 0.5 * max(length(e1 + e2), length(e1 - e2));
}

// The paper's mean-distance model: E / E_paper is a weighted mean of
// (dbar/|q - p|)^4, so it lies between the values at r_min and r_max.
float lambert_paper_bound(vec3 c, float h, vec3 e1, vec3 e2) {
    float d = length(c);
    float rho = auto_rho(e1, e2);
    float r_min = max(h, d - rho);
    float r_max = d + rho;
    float dbar2 = d * d + (dot(e1, e1) + dot(e2, e2)) / 12.0;
    float a = r_max * r_max / dbar2;
    float b = r_min * r_min / dbar2;
    return max(a * a - 1.0, 1.0 - b * b);
}

// The point form of E: second order in rho/d, but for 4 t rho/d; no bound
// where the horizon may cut the light.
float point_bound(vec3 c, float h, vec3 e1, vec3 e2, vec3 n) {
    float rho = auto_rho(e1, e2);
    float d = length(c);
    float r_min = max(h, d - rho);
    float r_max = d + rho;
    float zc = dot(n, c);
    float spread = 0.5 * (abs(dot(n, e1)) + abs(dot(n, e2)));
    if (zc + spread <= 0.0) {
        return 0.0;
    }
    if (!(zc > spread) || !(r_min > 0.0)) {
        return AUTO_UNBOUNDED;
    }
    float t = spread / zc;
    float d2 = d * d;
    float m2 = (dot(e1, e1) + dot(e2, e2)) / 12.0;
    vec3 w = c * (1.0 / d);
    float q2 = (dot(w, e1) * dot(w, e1) + dot(w, e2) * dot(w, e2)) / 12.0;
    float lo = r_min / d;
    float hi = r_max / d;
    float big_g = max(1.0 / (lo * lo * lo * lo) - 1.0, 1.0 - 1.0 / (hi * hi * hi * hi));
    float mean_u2 = 8.0 * q2 / d2 + 2.0 * rho * rho * m2 / (d2 * d2);
    float lo8 = lo * lo * lo * lo * lo * lo * lo * lo;
    float r = 3.0 * mean_u2 / lo8;
    float x = max(2.0 * m2 / d2 + t * big_g, r - 2.0 * m2 / d2 + t * big_g);
    return x < 1.0 ? x / (1.0 - x) : AUTO_UNBOUNDED;
}

// The point form of S: the lobe within cos(theta +- alpha)^s, alpha =
// asin(rho/d), and the solid angle's density between r_min and r_max.
float phong_point_bound(vec3 c, float h, vec3 e1, vec3 e2, vec3 n, vec3 r, int s) {
    float rho = auto_rho(e1, e2);
    float d = length(c);
    float r_min = max(h, d - rho);
    float r_max = d + rho;
    float spread = 0.5 * (abs(dot(n, e1)) + abs(dot(n, e2)));
    if (!(dot(n, c) > spread) || !(r_min > 0.0) || !(rho < d)) {
        return AUTO_UNBOUNDED;
    }
    float theta = acos(clamp(dot(r, c) / d, -1.0, 1.0));
    float alpha = asin(rho / d);
    if (!(theta + alpha < 0.5 * PI)) {
        return AUTO_UNBOUNDED;
    }
    float cos_t = cos(theta);
    float lower = powi_(cos(theta + alpha) / cos_t, s) * powi_(d / r_max, 3);
    float upper = powi_(cos(max(theta - alpha, 0.0)) / cos_t, s) * powi_(d / r_min, 3);
    if (!(lower > 0.0) || !(upper < AUTO_UNBOUNDED)) {
        return AUTO_UNBOUNDED;
    }
    return max(1.0 / lower - 1.0, 1.0 - 1.0 / upper);
}

// The forms a frame chose for a light (the word's bits 0-1 for E, 2-3 for
// S; docs/math.md section 15.1; twin: technique::area::choice): one form at
// every pixel wherever a bound over all the light reaches decided it,
// the pixel's own choice where not. The word is the same at every pixel,
// so its branches do not diverge.
const int AUTO_EXACT = 0;
const int AUTO_PAPER = 1;
const int AUTO_PER_PIXEL = 2;

// The point form of E.
const int AUTO_POINT = 3;

// E / I by the point form, the paper's mean-distance model or exactly,
// whichever is cheapest within eps where the pixel chooses; by the form
// the frame chose where it did. The exact form computes its own height, so
// the centre and height are taken only for the others; the bounds sit
// inside the per-pixel branch (naga lowers && to both operands), and each
// form has one call site.
float lambert_auto(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, float eps, int choice) {
    int form = choice & 3;
    if (form != AUTO_EXACT) {
        vec3 c = centre_from(corner, e1, e2, p);
        float h = light_height(corner, e1, e2, p);
        if (!(h > 0.0)) {
            return 0.0;
        }
        if (form == AUTO_PER_PIXEL) {
            if (point_bound(c, h, e1, e2, n) <= eps) {
                form = AUTO_POINT;
            } else if (lambert_paper_bound(c, h, e1, e2) <= eps) {
                form = AUTO_PAPER;
            }
        }
        if (form == AUTO_POINT) {
            float d2 = dot(c, c);
            return h * max(dot(n, c), 0.0) / (d2 * d2);
        }
        if (form == AUTO_PAPER) {
            return lambert_paper_at(c, h, e1, e2, n, true);
        }
    }
    return lambert_exact(corner, e1, e2, p, n);
}

// S / I by the point form within eps where the pixel chooses, else
// exactly (a frame never chooses the point form for a whole light).
float phong_auto(vec3 corner, vec3 e1, vec3 e2, vec3 p, vec3 n, vec3 r, int s, float eps, int choice) {
    if (((choice >> 2) & 3) == AUTO_PER_PIXEL) {
        vec3 c = centre_from(corner, e1, e2, p);
        float h = light_height(corner, e1, e2, p);
        if (!(h > 0.0)) {
            return 0.0;
        }
        if (phong_point_bound(c, h, e1, e2, n, r, s) <= eps) {
            float d = length(c);
            return h / (d * d * d) * powi_(max(dot(r, c) / d, 0.0), s);
        }
    }
    return phong_exact(corner, e1, e2, p, n, r, s);
}
