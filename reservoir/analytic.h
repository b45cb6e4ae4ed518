// Analytic solutions of linear diffusion of pressure, dp/dt = eta lap(p), eta = k / (mu phi c_t)
// [m^2/s], used by the tests and `reservoir accuracy`.
//
// Linear, finite: p(0,t) = p_w, no flow at x = L, p(x,0) = p_i (Carslaw & Jaeger 1959, sec. 3.3):
//   Fourier series  p = p_w + (p_i - p_w) sum_n 4/((2n+1) pi) sin((2n+1) pi x/(2L)) exp(-(2n+1)^2 pi^2 eta t/(4 L^2))
//   image (erfc)    p = p_w + (p_i - p_w) [1 - sum_n (-1)^n (erfc((2nL + x)/(2 sqrt(eta t))) + erfc((2(n+1)L - x)/(2 sqrt(eta t))))]
//   (the same function; the erfc form converges fast at small eta t / L^2, the Fourier one at large).
// Radial, line source at constant rate q (reservoir volume per second) in an infinite layer of
// thickness h (Theis 1935):  p_i - p(r,t) = q mu / (4 pi k h) E1(r^2 / (4 eta t)).
#pragma once

namespace reservoir::analytic {

double linear_fourier(double x, double t, double length, double eta, double p_i, double p_w);
double linear_erfc(double x, double t, double length, double eta, double p_i, double p_w);
double linear_depletion(double x, double t, double length, double eta, double p_i, double p_w);  // the faster form
double exponential_integral_e1(double x);  // E1(x) = int_x^inf e^-u / u du, x > 0; relative error < 1e-14
double theis_drawdown(double r, double t, double q, double mu, double k, double h, double eta);
// A step of concentration 1 entering x = 0 of a semi-infinite column at t = 0, velocity v (m/s),
// dispersion D (m^2/s) (Ogata & Banks 1961, USGS Prof. Paper 411-A):
//   c = 1/2 [erfc((x - v t)/(2 sqrt(D t))) + exp(v x / D) erfc((x + v t)/(2 sqrt(D t)))]
// (the second term as exp(v x/D - z^2) erfcx(z), so it neither overflows nor underflows).
double advection_dispersion_step(double x, double t, double v, double D);

}  // namespace reservoir::analytic
