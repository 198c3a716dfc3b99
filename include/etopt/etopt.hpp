// etopt/etopt.hpp - the whole library: include this.
#pragma once

#include "etopt/agent.hpp"
#include "etopt/cost.hpp"
#include "etopt/driver.hpp"
#include "etopt/error.hpp"
#include "etopt/graph.hpp"
#include "etopt/ladrc_observer.hpp"
#include "etopt/plant.hpp"
#include "etopt/problem.hpp"
#include "etopt/trigger.hpp"
#include "etopt/version.hpp"
#include "etopt/virtual_agent.hpp"
