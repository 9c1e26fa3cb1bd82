#pragma once

#include <string>

#include "sw/fit/least_squares.hpp"
#include "sw/fit/measured_curve.hpp"
#include "sw/fit/three_element.hpp"

namespace rheosim {

// What a test holds and what it measures: creep holds a force (displacement is fitted),
// relaxation imposes a displacement (force is fitted), indentation drives a scenario's
// indenter (its reaction force is fitted).
enum class CurveTest { creep, relaxation, indentation };
const char* to_string(CurveTest test);

// The column of a test that the fit predicts ("displacement_m" or the force column).
std::string fitted_column(CurveTest test, const MeasuredCurve& curve);
const std::vector<double>& fitted_values(CurveTest test, const MeasuredCurve& curve);

// Creep or relaxation of one element: the parameter starts follow from the curve (a creep's
// long-time slope F0/c2 and intercept F0/k1; a relaxation's secant stiffness), with several
// time constants, so that LM is not caught in a local minimum.
FitResult fit_three_element(CurveTest test, const MeasuredCurve& curve);

// The element's prediction of the fitted column for parameters p (k1, c1, c2), as the fit
// compares it: creep displacement, relaxation force, both from rest at zero at the first
// sample (the tester's tare).
std::vector<double> predict_three_element(CurveTest test, const MeasuredCurve& curve,
                                          const ThreeElementParams& p);

// Which test a curve looks like: the column that varies least over the second half of the
// record, relative to its largest magnitude, is the one the tester held.
CurveTest guess_test(const MeasuredCurve& curve);

// k1, c1, c2 from a fit's parameters (named so).
ThreeElementParams three_element_params(const FitResult& fit);

}  // namespace rheosim
