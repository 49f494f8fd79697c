// Shared by every furrow kernel: the storage precision (a numerics choice, -DSTORAGE_HALF) and
// the schedule's texels per work-item (-DTPI). Maps are stored as float, or as half through
// vload_half/vstore_half (no cl_khr_fp16 needed); arithmetic is always float.
#ifndef TPI
#define TPI 1
#endif

#ifdef STORAGE_HALF
typedef half storage_t;
#define LOAD4(p, i) vload_half4((i), (p))
#define STORE4(v, p, i) vstore_half4_rte((v), (i), (p))
#define LOAD1(p, i) vload_half((i), (p))
#define STORE1(v, p, i) vstore_half_rte((v), (i), (p))
#define LOAD3(p, i) vload_half3((i), (p))
#define STORE3(v, p, i) vstore_half3_rte((v), (i), (p))
// Four texels (16 values) starting at value offset o, any alignment.
#define LOAD16(p, o) vload_half16(0, (p) + (o))
#define STORE16(v, p, o) vstore_half16_rte((v), 0, (p) + (o))
#else
typedef float storage_t;
#define LOAD4(p, i) vload4((i), (p))
#define STORE4(v, p, i) vstore4((v), (i), (p))
#define LOAD1(p, i) ((p)[(i)])
#define STORE1(v, p, i) ((p)[(i)] = (v))
#define LOAD3(p, i) vload3((i), (p))
#define STORE3(v, p, i) vstore3((v), (i), (p))
#define LOAD16(p, o) vload16(0, (p) + (o))
#define STORE16(v, p, o) vstore16((v), 0, (p) + (o))
#endif

// (normalize(v.xyz), v.w), a zero vector kept zero: a blurred normal and its confidence.
float4 normalized_xyz(float4 v) {
  const float l = sqrt(dot(v.xyz, v.xyz));
  v.xyz = l > 0.0f ? (1.0f / l) * v.xyz : (float3)(0.0f);
  return v;
}
