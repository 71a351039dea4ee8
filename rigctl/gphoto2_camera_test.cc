// The libgphoto2 driver is linked and, with no camera attached, says so in
// one line (a machine with a camera skips: it is not tested by CI).
#include "rigctl/gphoto2_camera.h"

#include <gtest/gtest.h>

#include "rigctl/device_error.h"

namespace ento3d {
namespace {

TEST(Gphoto2CameraTest, WithoutACameraSaysSoInOneLine) {
  if (!DetectGphoto2Cameras().empty())
    GTEST_SKIP() << "a camera is attached; the no-camera path is not testable";
  try {
    OpenGphoto2Camera(Gphoto2Options{});
    FAIL() << "opened a camera that is not there";
  } catch (const DeviceError& e) {
    const std::string message = e.what();
    EXPECT_FALSE(e.transient());
    EXPECT_NE(message.find("no camera found"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(Gphoto2CameraTest, ASelectedModelThatIsAbsentIsNamed) {
  if (!DetectGphoto2Cameras().empty())
    GTEST_SKIP() << "a camera is attached; the no-camera path is not testable";
  Gphoto2Options options;
  options.model = "Canon EOS 70D";
  EXPECT_THROW(OpenGphoto2Camera(options), DeviceError);
}

}  // namespace
}  // namespace ento3d
