// scenes/whitted.json rewritten for POV-Ray 3.7, written by hand for a side-by-side benchmark.
// Render: povray +Ibench/peers/whitted.pov +W640 +H480 -A -D +FN File_Gamma=sRGB +O<out>.png
//
// Coordinates are rt's, copied unchanged (rt is right-handed, POV-Ray left-handed); the camera's
// "right -x" below keeps the image unmirrored.
// Colours are linear; the PNG is sRGB-encoded (rt writes the sRGB curve; File_Gamma=sRGB here).

#version 3.7;

global_settings {
  assumed_gamma 1.0
  // rt: render.ambient I_a, added as k_a * I_a with k_a = k_d (after the checker).
  // POV-Ray: finish ambient (1 below) * pigment * ambient_light, the same product.
  ambient_light rgb <0.12, 0.12, 0.14>
  // rt's max_depth 8 (its default, src/scene.h) allows 8 secondary rays below the camera ray.
  // POV-Ray counts the camera ray as level 1 and traces levels 1..max_trace_level, so 9 here
  // is the same camera ray + 8 bounces (checked: rt --max-depth 1 matches max_trace_level 2,
  // not 1 or 3). Both return black where the depth cuts a ray.
  max_trace_level 9
  // rt: render.min_weight 0.001 cuts a ray whose path weight (product of k_r / k_t) is below it
  // in every channel; adc_bailout cuts on POV-Ray's scalar ray weight, similar but not identical.
  adc_bailout 0.001
}

// ---- camera: from [0, 1.2, 7], to [0, 0.1, 0], up [0, 1, 0], fov_y 40 ----
// POV-Ray's angle is the HORIZONTAL field of view: 2*atan(tan(fov_y/2) * aspect), 51.774 deg at
// 4:3. look_at rebuilds the camera basis left-handed (right = sky x direction), which would
// show rt's scene mirrored; "right -x*Aspect" keeps the handedness right, as rt's. Checked:
// explicit direction/right/up vectors built the way rt builds its camera (right =
// normalize(F x up), up = right x F) give a byte-identical image. Both renderers put the ray
// through the pixel centre (POV-Ray 3.7.0 without antialiasing; moving POV-Ray's rays by half
// a pixel raised the pixels differing by more than 8/255 from 76 to about 27,000).
#declare From = <0, 1.2, 7>;
#declare To = <0, 0.1, 0>;
#declare FovY = 40;
#declare Aspect = image_width / image_height;
camera {
  perspective
  location From
  look_at To
  sky y
  right -x * Aspect
  up y
  angle 2 * degrees(atan(tan(radians(FovY / 2)) * Aspect))
}

// rt: rays that hit nothing return render.background (camera, reflected and refracted alike).
background { rgb <0.35, 0.55, 0.9> }

// ---- lights ----
// rt: point light, intensity 0.85, attenuation [1, 0, 0] (none).
light_source { <4, 7, 6> color rgb 0.85 }

// rt: point light, color [1, 0.9, 0.75] * intensity 1.4, f_att(d) = min(1, 1/(1 + 0.04d + 0.008d^2)).
// POV-Ray has only 2/(1 + (d/fade_distance)^fade_power), which is 2 at d = 0 and falls off with
// a single power. bench/peers/fit_attenuation.py fits k * 2/(1 + (d/fade_distance)^fade_power)
// (least squares in absolute attenuation over this light's distance to every pixel's floor
// point and to points on each object, 5.1 to ~20 units for everything near the camera):
// k = 0.4584 (folded into the colour), fade_distance 9.900, fade_power 1.821. That is within
// 0.5% of rt's factor for d in [5, 20], -1.9% at d = 3, +3% at d = 40 and +14% at d = 100 (the
// far floor, where the light is down to 1% of its intensity). With k fixed at 1 the best fit
// is off by +26% at d = 3 and +13% at d = 20.
light_source {
  <-5, 4, 3>
  color rgb <1, 0.9, 0.75> * 1.4 * 0.4584
  fade_distance 9.900
  fade_power 1.821
}

// ---- materials ----
// rt: I = k_a*I_a + sum S*f_att*I_l*(k_d*max(0,N.L) + k_s*max(0,R.V)^n) + k_r*I(R) + k_t*I(T).
// POV-Ray: pigment = k_d, finish diffuse 1 (brilliance 1: the plain cosine), phong = k_s
// (scalar: every k_s in the scene is grey) with phong_size = n, reflection = k_r (constant,
// no fresnel, no metallic), transmit = k_t. POV-Ray's phong lobe is (reflect(eye, N).L)^n,
// the same number as rt's (reflect(-L, N).V)^n; it tints the highlight by the light colour only.
// Differences: POV-Ray drops a light when N.L < 1e-10 (rt: N.L <= 0); POV-Ray scales diffuse
// and ambient by the pigment's opacity (1 - transmit), rt does not (only the glass is
// transparent and its k_d is 0, so nothing changes here); highlights are not scaled in either.
#declare FloorFinish = finish { ambient 1 diffuse 1 phong 0.1 phong_size 16 }

// rt's checker on a plane: cell parity of (u, v) in the plane's own frame; for the normal
// (0, 1, 0) rt's tangent frame gives u = x, v = -z (relative to the plane's point [0, -1, 0]),
// and the checker colour shows where floor(x) + floor(z) is even (floor(-z) = -floor(z) - 1).
// POV-Ray's checker shows its first colour where floor(x) + floor(y) + floor(z) is even, so the
// pattern is moved so that the floor (y = -1) sits at pattern y = 0.5, where floor(y) = 0
// (y = -1 itself would sit on a cell boundary and flip with rounding).
plane {
  y, -1
  pigment {
    checker color rgb <0.95, 0.85, 0.1>, color rgb <0.85, 0.08, 0.05>
    translate <0, -1.5, 0>
  }
  finish { FloorFinish }
}

// mirror: k_d 0.05, k_s 0.8, n 120, k_r 0.85.
sphere {
  <1.1, 0.35, -1.6>, 1.35
  pigment { color rgb 0.05 }
  finish { ambient 1 diffuse 1 phong 0.8 phong_size 120 reflection 0.85 }
}

// glass: k_d 0, k_s 0.9, n 200, k_r 0.06, k_t 0.9, ior 1.5, fresnel none.
// transmit 0.9 (not filter: rt's k_t is not tinted by k_d). Shadow rays: both multiply the
// light by 0.9 per crossing (POV-Ray: filter*colour + transmit), no refraction of shadow rays.
// Total internal reflection: rt sends k_r + k_t = 0.96 to the reflected ray; POV-Ray replaces
// the transmitted and the reflected term by one reflected ray at weight 1.0.
sphere {
  <-0.7, 0.0, 1.2>, 1.0
  pigment { color rgbt <0, 0, 0, 0.9> }
  finish { ambient 1 diffuse 1 phong 0.9 phong_size 200 reflection 0.06 }
  interior { ior 1.5 }
}

// plastic: k_d [0.15, 0.35, 0.85], k_s 0.6, n 48.
sphere {
  <-2.7, -0.4, -1.0>, 0.6
  pigment { color rgb <0.15, 0.35, 0.85> }
  finish { ambient 1 diffuse 1 phong 0.6 phong_size 48 }
}

// jade icosahedron: scenes/icosahedron.obj (no transform in the scene file), its 12 vertices
// and 20 faces in the file's order. Both renderers shade both sides (the normal is turned to
// face the ray), so the winding does not matter. k_d [0.2, 0.65, 0.35], k_s 0.3, n 24.
mesh {
  triangle { <1.958275, 0.202923, 0.900000>, <1.747077, -0.350000, 1.241725>, <2.300000, -0.008275, 1.452923> }
  triangle { <1.958275, 0.202923, 0.900000>, <2.300000, -0.008275, 1.452923>, <2.641725, 0.202923, 0.900000> }
  triangle { <1.958275, 0.202923, 0.900000>, <2.641725, 0.202923, 0.900000>, <2.300000, -0.008275, 0.347077> }
  triangle { <1.958275, 0.202923, 0.900000>, <2.300000, -0.008275, 0.347077>, <1.747077, -0.350000, 0.558275> }
  triangle { <1.958275, 0.202923, 0.900000>, <1.747077, -0.350000, 0.558275>, <1.747077, -0.350000, 1.241725> }
  triangle { <2.641725, 0.202923, 0.900000>, <2.300000, -0.008275, 1.452923>, <2.852923, -0.350000, 1.241725> }
  triangle { <2.300000, -0.008275, 1.452923>, <1.747077, -0.350000, 1.241725>, <2.300000, -0.691725, 1.452923> }
  triangle { <1.747077, -0.350000, 1.241725>, <1.747077, -0.350000, 0.558275>, <1.958275, -0.902923, 0.900000> }
  triangle { <1.747077, -0.350000, 0.558275>, <2.300000, -0.008275, 0.347077>, <2.300000, -0.691725, 0.347077> }
  triangle { <2.300000, -0.008275, 0.347077>, <2.641725, 0.202923, 0.900000>, <2.852923, -0.350000, 0.558275> }
  triangle { <2.641725, -0.902923, 0.900000>, <2.852923, -0.350000, 1.241725>, <2.300000, -0.691725, 1.452923> }
  triangle { <2.641725, -0.902923, 0.900000>, <2.300000, -0.691725, 1.452923>, <1.958275, -0.902923, 0.900000> }
  triangle { <2.641725, -0.902923, 0.900000>, <1.958275, -0.902923, 0.900000>, <2.300000, -0.691725, 0.347077> }
  triangle { <2.641725, -0.902923, 0.900000>, <2.300000, -0.691725, 0.347077>, <2.852923, -0.350000, 0.558275> }
  triangle { <2.641725, -0.902923, 0.900000>, <2.852923, -0.350000, 0.558275>, <2.852923, -0.350000, 1.241725> }
  triangle { <2.300000, -0.691725, 1.452923>, <2.852923, -0.350000, 1.241725>, <2.300000, -0.008275, 1.452923> }
  triangle { <1.958275, -0.902923, 0.900000>, <2.300000, -0.691725, 1.452923>, <1.747077, -0.350000, 1.241725> }
  triangle { <2.300000, -0.691725, 0.347077>, <1.958275, -0.902923, 0.900000>, <1.747077, -0.350000, 0.558275> }
  triangle { <2.852923, -0.350000, 0.558275>, <2.300000, -0.691725, 0.347077>, <2.300000, -0.008275, 0.347077> }
  triangle { <2.852923, -0.350000, 1.241725>, <2.852923, -0.350000, 0.558275>, <2.641725, 0.202923, 0.900000> }
  pigment { color rgb <0.2, 0.65, 0.35> }
  finish { ambient 1 diffuse 1 phong 0.3 phong_size 24 }
}
