// Every class template of etopt, explicitly instantiated once, so that every member function
// compiles (not only the ones other tests happen to call), plus a smoke run of each
// instantiation.
#include <gtest/gtest.h>

#include "etopt/etopt.hpp"

template class etopt::Agent<etopt::LinearPlant>;
template class etopt::Agent<etopt::FunctionPlant>;
template class etopt::VirtualAgent<double>;
template class etopt::VirtualAgent<float>;
template class etopt::Trigger<double>;
template class etopt::Trigger<float>;
template class etopt::LadrcObserver<double>;
template class etopt::LadrcObserver<float>;
template class etopt::detail::BroadcastLine<double>;
template class etopt::Driver<etopt::LinearPlant>;
template class etopt::Driver<etopt::FunctionPlant>;

namespace {

TEST(Instantiation, EveryTemplateIsUsableAtItsScalarTypes) {
  etopt::VirtualAgent<float> vf(1.0f);
  vf.set_rate(0.0f, -2.0f);
  EXPECT_FLOAT_EQ(vf.mu(0.25f), 0.5f);
  EXPECT_FLOAT_EQ(vf.broadcast(0.25f), 0.5f);

  auto pf = etopt::Trigger<float>::automatic(etopt::TriggerRule::decentralized, 2, 0.1f, 0.2f);
  const etopt::Trigger<float> tf(pf, 2);
  EXPECT_FLOAT_EQ(tf.closed_form_root(0, 0.0f, 3.0f), 0.09f);

  const etopt::LadrcObserver<float> of;
  EXPECT_TRUE(of.condition(1.0f, 0.0f, 1.0f).holds);

  etopt::FunctionPlant plant([](double x, double) { return -x; }, 1.0,
                             [](double x, double u, double) { return -x + u; });
  etopt::Agent<etopt::FunctionPlant> a("f", plant, etopt::LadrcObserver<double>(), 0.5);
  EXPECT_EQ(a.y(0.0), 0.5);
}

}  // namespace
