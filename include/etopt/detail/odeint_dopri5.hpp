// etopt/detail/odeint_dopri5.hpp - the parts of Boost.Odeint that etopt uses: the dopri5
// stepper, its controlled and dense-output forms, make_dense_output and odeint_error. Not
// <boost/numeric/odeint.hpp>, which brings every stepper, uBLAS and Boost.Math along and costs
// every translation unit that includes the library ~1.4 s more of g++ front end.
#pragma once

#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/dense_output_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/generation/generation_dense_output_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/generation/generation_runge_kutta_dopri5.hpp>
#include <boost/numeric/odeint/stepper/generation/make_dense_output.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>
#include <boost/numeric/odeint/util/odeint_error.hpp>
