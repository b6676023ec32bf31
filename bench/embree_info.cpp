// Prints what this machine's Embree reports about itself (version, selected ISA), for results.md.
#include <cstdio>

#include <embree3/rtcore.h>

int main() {
  // verbose=1 makes Embree print its configuration, including the ISA it selected, on stdout.
  RTCDevice device = rtcNewDevice("verbose=1");
  if (!device) {
    std::fprintf(stderr, "cannot create an Embree device\n");
    return 1;
  }
  std::printf("embree_version %ld\n",
              long(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION)));
  std::printf("native_ray4 %ld native_ray8 %ld native_ray16 %ld\n",
              long(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED)),
              long(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)),
              long(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)));
  rtcReleaseDevice(device);
  return 0;
}
