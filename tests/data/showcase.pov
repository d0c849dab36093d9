// examples/showcase.toml written by hand in POV-Ray SDL (until povexport writes it): the
// reference image for tests/test_render.py. Keep the two files in step.
#version 3.7;
global_settings { assumed_gamma 1.0 ambient_light rgb <1,1,1> max_trace_level 5 }
camera { location <0,3.2,-9> right x*image_width/image_height angle 55 look_at <0,0.9,0> }
background { rgb <0.08,0.1,0.16> }
light_source { <6,10,-7> color rgb <1,0.96,0.9> }
light_source { <-8,5,-3> color rgb <0.35,0.4,0.5> }
plane { <0,1,0>, 0 texture { pigment { rgb <0.55,0.55,0.6> } finish { ambient 0.08 diffuse 0.7 reflection 0.25 } } }
sphere { <0,1,0>, 1 texture { pigment { rgb <0.8,0.15,0.1> } finish { ambient 0.1 diffuse 0.6 phong 0.8 phong_size 60 reflection 0.3 } } }
box { <-0.6,0,-0.6>, <0.6,1.2,0.6> texture { pigment { rgb <0.9,0.65,0.25> } finish { specular 0.4 roughness 0.02 } } rotate <0,30,0> translate <-3,0,0.8> }
cylinder { <0,0,0>, <0,2.2,0>, 0.35 texture { pigment { rgb <0.2,0.6,0.9> } finish { phong 0.5 phong_size 30 } } translate <3,0,1.5> }
cone { <0,0,0>, 0.7, <0,1.8,0>, 0 texture { pigment { rgb <0.3,0.85,0.35> } finish { brilliance 2 diffuse 0.8 } } translate <1.8,0,-1.8> }
disc { <0,0.02,0>, <0,1,0>, 1.1, 0.4 texture { pigment { rgb <0.95,0.95,0.95> } } translate <-1.7,0,-2.2> }
torus { 0.9, 0.25 texture { pigment { rgb <0.85,0.7,0.2> } finish { phong 0.9 phong_size 80 reflection 0.15 } } rotate <70,0,0> rotate <0,-25,0> translate <-1.2,1.2,2.4> }
triangle { <2.2,0,3.2>, <4.2,0,3>, <3.2,2.6,3.6> texture { pigment { rgb <0.75,0.3,0.8> } } }
mesh2 { vertex_vectors { 5, <-0.6,0,-0.6>, <0.6,0,-0.6>, <0.6,0,0.6>, <-0.6,0,0.6>, <0,1.1,0> }
  face_indices { 6, <0,4,1>, <1,4,2>, <2,4,3>, <3,4,0>, <0,1,2>, <0,2,3> }
  texture { pigment { rgb <0.95,0.45,0.6> } finish { ambient 0.15 diffuse 0.6 specular 0.3 roughness 0.05 } }
  scale <1.2,1.4,1.2> rotate <0,20,0> translate <-3.9,0,3.4> }
