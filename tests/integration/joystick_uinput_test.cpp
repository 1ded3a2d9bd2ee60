// The evdev path for real: the test creates a virtual game controller through
// /dev/uinput (an Xbox 360 pad's codes and ranges), moves its sticks and
// presses its buttons, unplugs it and plugs it back in, while teleop reads it
// through libevdev like any pad; the test checks teleop's OperatorInput and
// the planner's response on DDS.
//
// Needs the kernel's uinput and evdev: the development machines have
// neither, so on them this test skips, and the VM runner (a Debian kernel
// under qemu, tests/vm/run-in-vm.sh) runs the same binary: ctest -L vm.
#include <fcntl.h>
#include <linux/input.h>
#include <gtest/gtest.h>
#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "chassis/service/service.hpp"
#include "chassis/testing/process.hpp"
#include "operator_bus.hpp"

namespace chassis {
namespace {

using namespace std::chrono_literals;
using testing::Clock;
using testing::OperatorBus;
using testing::Process;

constexpr const char* kName = "chassis virtual gamepad";

// A uinput device with the xpad driver's capabilities.
class VirtualPad {
 public:
  VirtualPad() {
    libevdev* d = libevdev_new();
    libevdev_set_name(d, kName);
    libevdev_set_id_bustype(d, BUS_USB);
    libevdev_set_id_vendor(d, 0x045e);
    libevdev_set_id_product(d, 0x028e);
    auto axis = [&](unsigned code, int lo, int hi, int fuzz, int flat) {
      input_absinfo a{};
      a.minimum = lo;
      a.maximum = hi;
      a.fuzz = fuzz;
      a.flat = flat;
      libevdev_enable_event_code(d, EV_ABS, code, &a);
    };
    axis(ABS_X, -32768, 32767, 16, 128);
    axis(ABS_Y, -32768, 32767, 16, 128);
    axis(ABS_RX, -32768, 32767, 16, 128);
    axis(ABS_RY, -32768, 32767, 16, 128);
    axis(ABS_Z, 0, 255, 0, 0);
    axis(ABS_RZ, 0, 255, 0, 0);
    axis(ABS_HAT0X, -1, 1, 0, 0);
    axis(ABS_HAT0Y, -1, 1, 0, 0);
    for (unsigned b : {BTN_SOUTH, BTN_EAST, BTN_NORTH, BTN_WEST, BTN_TL, BTN_TR, BTN_SELECT, BTN_START, BTN_MODE,
                       BTN_THUMBL, BTN_THUMBR}) {
      libevdev_enable_event_code(d, EV_KEY, b, nullptr);
    }
    const int rc = libevdev_uinput_create_from_device(d, LIBEVDEV_UINPUT_OPEN_MANAGED, &ui_);
    libevdev_free(d);
    if (rc != 0) throw std::runtime_error(std::string("cannot create the uinput device: ") + std::strerror(-rc));
  }
  ~VirtualPad() { libevdev_uinput_destroy(ui_); }
  VirtualPad(const VirtualPad&) = delete;
  VirtualPad& operator=(const VirtualPad&) = delete;

  void set(unsigned type, unsigned code, int value) {
    libevdev_uinput_write_event(ui_, type, code, value);
    libevdev_uinput_write_event(ui_, EV_SYN, SYN_REPORT, 0);
  }
  [[nodiscard]] std::string node() const {
    const char* n = libevdev_uinput_get_devnode(ui_);
    return n != nullptr ? n : "?";
  }

 private:
  libevdev_uinput* ui_ = nullptr;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int count(const OperatorBus& bus, std::string_view key) {
  int n = 0;
  for (const auto& d : bus.diagnostics()) n += d.msg.key == key;
  return n;
}

TEST(JoystickUinput, AVirtualPadThroughLibevdevDrivesStopsWhenUnpluggedAndReconnects) {
  const int fd = ::open("/dev/uinput", O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    GTEST_SKIP() << "needs /dev/uinput (" << std::strerror(errno)
                 << "): this kernel has no uinput; `ctest -L vm` runs this test in a VM that has it";
  }
  ::close(fd);

  const auto iso = testing::isolate_dds();
  testing::TempDir dir;
  auto text = read_file(testing::source_path("deploy/config/teleop-joystick.yaml"));
  const auto at = text.find("  device_name:");
  text.replace(at, text.find('\n', at) - at, std::string("  device_name: \"") + kName + "\"");
  const auto ri = text.find("reconnect_interval_ms: 500");
  text.replace(ri, 26, "reconnect_interval_ms: 1000");
  Process planner({testing::bin("planner"), "--config", testing::source_path("deploy/config/planner.yaml")}, iso.env());
  ASSERT_TRUE(planner.wait_for_output("planner ready", 30s)) << planner.output();
  OperatorBus bus(iso);

  auto pad = std::make_unique<VirtualPad>();
  Process teleop({testing::bin("teleop"), "--config", dir.write("teleop.yaml", text)}, iso.env());
  ASSERT_TRUE(OperatorBus::until([&] { return count(bus, "joystick.connected") == 1 && !bus.inputs().empty(); }, 30s))
      << "no OperatorInput from the virtual pad at " << pad->node() << " (in a VM: is loopback up?)\n"
      << bus.diagnostic_keys() << teleop.output();
  EXPECT_EQ(bus.inputs().back().msg.input, msg::InputSource::Joystick);
  EXPECT_FALSE(bus.inputs().back().msg.deadman);

  // LB (deadman), left stick fully forward: the planner's normal scale, 0.5 m/s.
  pad->set(EV_KEY, BTN_TL, 1);
  pad->set(EV_ABS, ABS_Y, -32768);
  ASSERT_TRUE(OperatorBus::until([&] { return bus.setpoints().back().msg.vx_mps == 0.5; }, 10s))
      << bus.diagnostic_keys();
  {
    const auto in = bus.inputs().back().msg;
    EXPECT_TRUE(in.deadman);
    EXPECT_DOUBLE_EQ(in.stick_x, 1.0);
    EXPECT_NE(in.buttons & (1u << (BTN_TL - BTN_JOYSTICK)), 0u);
  }

  // Unplugged mid-motion: teleop goes silent, the planner's timeout stops.
  pad.reset();
  ASSERT_TRUE(OperatorBus::until([&] { return count(bus, "joystick.lost") == 1; }, 5s)) << teleop.output();
  const auto lost = Clock::now();
  ASSERT_TRUE(OperatorBus::until([&] { return bus.setpoints().back().msg.vx_mps == 0.0; }, 5s));
  std::this_thread::sleep_for(500ms);
  for (const auto& in : bus.inputs()) EXPECT_LT(in.at, lost + 50ms) << "published after the pad was gone";
  EXPECT_TRUE(bus.has_diagnostic("operator_input.timeout"));

  // Plugged back in with LB already held and the stick forward: the deadman
  // counts only after LB has been released once.
  pad = std::make_unique<VirtualPad>();
  pad->set(EV_KEY, BTN_TL, 1);
  pad->set(EV_ABS, ABS_Y, -32768);
  ASSERT_TRUE(OperatorBus::until([&] { return count(bus, "joystick.connected") == 2; }, 10s)) << teleop.output();
  std::this_thread::sleep_for(300ms);
  {
    const auto in = bus.inputs().back().msg;
    EXPECT_DOUBLE_EQ(in.stick_x, 1.0);
    EXPECT_FALSE(in.deadman) << "LB was held when the pad appeared";
    EXPECT_EQ(bus.setpoints().back().msg.vx_mps, 0.0);
  }
  // LB released and pressed again arms the deadman, but the stick never left
  // full forward: an operator back after a timeout is held at rest until it
  // has been seen at neutral (the planner's rule, docs/safety.md).
  pad->set(EV_KEY, BTN_TL, 0);
  std::this_thread::sleep_for(100ms);
  pad->set(EV_KEY, BTN_TL, 1);
  ASSERT_TRUE(OperatorBus::until([&] { return !bus.inputs().empty() && bus.inputs().back().msg.deadman; }, 5s));
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(bus.setpoints().back().msg.vx_mps, 0.0) << "resumed without being seen at neutral";
  EXPECT_TRUE(bus.has_diagnostic("operator_input.returned"));
  // Stick centred and LB let go once: then LB and the stick drive again.
  pad->set(EV_KEY, BTN_TL, 0);
  pad->set(EV_ABS, ABS_Y, 0);
  std::this_thread::sleep_for(200ms);
  pad->set(EV_KEY, BTN_TL, 1);
  pad->set(EV_ABS, ABS_Y, -32768);
  ASSERT_TRUE(OperatorBus::until([&] { return bus.setpoints().back().msg.vx_mps == 0.5; }, 10s));
  EXPECT_TRUE(bus.inputs().back().msg.deadman);

  // B: the planner's e-stop.
  pad->set(EV_KEY, BTN_EAST, 1);
  ASSERT_TRUE(OperatorBus::until([&] { return !bus.setpoints().back().msg.enable; }, 5s));
  EXPECT_EQ(bus.setpoints().back().msg.vx_mps, 0.0);
  EXPECT_EQ(teleop.stop(), 0) << teleop.output();
  EXPECT_EQ(planner.stop(), 0) << planner.output();
}

}  // namespace
}  // namespace chassis
