{
  "width": 640,
  "height": 480,
  "rays": {
    "camera": 307200,
    "shadow": 765409,
    "reflection": 162377,
    "refraction": 168377,
    "total": 1403363
  },
  "cut": {
    "max_depth": 3,
    "min_weight": 42209,
    "ray_budget": 0
  },
  "primitives": {
    "spheres": 3,
    "cylinders": 0,
    "boxes": 0,
    "planes": 1,
    "meshes": 1,
    "triangles": 20,
    "instances": 0,
    "stored_triangles": 20
  },
  "memory": {
    "acceleration_bytes": 5760,
    "peak_rss_bytes": 22990848
  },
  "lights": 2,
  "backend": "embree",
  "primitive_tests": 0,
  "seconds": {
    "load": 0.000345198,
    "bvh_build": 0.003671921,
    "render": 0.085605353
  },
  "mrays_per_second": 16.393402407907832,
  "startup": {
    "command": 0.007087778001732659,
    "scene_loaded": 0.007756261999020353,
    "bvh_built": 0.011517737002577633,
    "first_tile": 0.014455105003435165,
    "images_written": 0.15067396700032987,
    "first_tile_unix": 1798197235.777333
  }
}
