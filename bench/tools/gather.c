/* What an AVX-512 gather of eight doubles costs against a plain 512-bit load, both
 * from an L1-resident [slot][lane] array of 64 slots x 16 lanes (the layout of a
 * lane-wise delay line): four independent gathers an iteration, 10^8 in all.
 *     gcc -O2 -mavx512f -mavx512dq bench/tools/gather.c -o /tmp/gather && /tmp/gather
 * The cycles assume 3.72 GHz (bench/tools/clock.c on the session-14 machine). */
#include <immintrin.h>
#include <stdio.h>
#include <time.h>
static double now(){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+t.tv_nsec*1e-9;}
double ring[64*16] __attribute__((aligned(64)));
int main(){
  for(int i=0;i<64*16;i++) ring[i]=i*1e-3;
  long n=100000000;
  // indices: slot (varies per lane, per iteration) * 16 + lane
  __m512i lane=_mm512_setr_epi64(0,1,2,3,4,5,6,7);
  __m512i slot=_mm512_setr_epi64(3,7,1,9,12,5,8,2);
  __m512i one=_mm512_set1_epi64(1), mask63=_mm512_set1_epi64(63), sixteen=_mm512_set1_epi64(16);
  __m512d a0=_mm512_setzero_pd(),a1=a0,a2=a0,a3=a0;
  double t0=now();
  for(long i=0;i<n;i+=4){
    __m512i s=_mm512_and_epi64(_mm512_add_epi64(slot,_mm512_set1_epi64(i)),mask63);
    __m512i idx=_mm512_add_epi64(_mm512_slli_epi64(s,4),lane);
    a0=_mm512_add_pd(a0,_mm512_i64gather_pd(idx,ring,8));
    a1=_mm512_add_pd(a1,_mm512_i64gather_pd(_mm512_add_epi64(idx,sixteen),ring,8));
    a2=_mm512_add_pd(a2,_mm512_i64gather_pd(_mm512_add_epi64(idx,_mm512_set1_epi64(32)),ring,8));
    a3=_mm512_add_pd(a3,_mm512_i64gather_pd(_mm512_add_epi64(idx,_mm512_set1_epi64(48)),ring,8));
  }
  double t1=now();
  double r[8]; _mm512_storeu_pd(r,_mm512_add_pd(_mm512_add_pd(a0,a1),_mm512_add_pd(a2,a3)));
  printf("gather zmm (8 f64): %.3f ns each, %.2f cycles at 3.72 GHz (%g)\n",(t1-t0)/n*1e9,(t1-t0)/n*3.72e9,r[0]);
  // plain loads for comparison
  a0=_mm512_setzero_pd();a1=a0;a2=a0;a3=a0;
  t0=now();
  for(long i=0;i<n;i+=4){
    long s=(i*16)&(63*16);
    a0=_mm512_add_pd(a0,_mm512_load_pd(ring+s));
    a1=_mm512_add_pd(a1,_mm512_load_pd(ring+((s+16)&(63*16))));
    a2=_mm512_add_pd(a2,_mm512_load_pd(ring+((s+32)&(63*16))));
    a3=_mm512_add_pd(a3,_mm512_load_pd(ring+((s+48)&(63*16))));
  }
  t1=now();
  _mm512_storeu_pd(r,_mm512_add_pd(_mm512_add_pd(a0,a1),_mm512_add_pd(a2,a3)));
  printf("load zmm: %.3f ns each, %.2f cycles (%g)\n",(t1-t0)/n*1e9,(t1-t0)/n*3.72e9,r[0]);
}
