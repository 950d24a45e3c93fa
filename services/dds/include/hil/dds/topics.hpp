// Topic names and the generated type behind each: the one table of the contract.
#pragma once

#include "hil.h"
#include "hilPubSubTypes.h"

namespace hil::dds {

template <class T>
struct Topic;

#define HIL_TOPIC(Type, topic_name)                 \
  template <>                                       \
  struct Topic<hil::Type> {                         \
    using PubSub = hil::Type##PubSubType;           \
    static constexpr const char* name = topic_name; \
  };

HIL_TOPIC(PlantState, "hil/plant_state")
HIL_TOPIC(ActuatorCommand, "hil/actuator_command")
HIL_TOPIC(ActuatorState, "hil/actuator_state")
HIL_TOPIC(ControllerStatus, "hil/controller_status")
HIL_TOPIC(AttitudeTarget, "hil/attitude_target")
HIL_TOPIC(Heartbeat, "hil/heartbeat")
HIL_TOPIC(EmergencyStop, "hil/emergency_stop")

#undef HIL_TOPIC

}  // namespace hil::dds
