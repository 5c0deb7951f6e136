/* The core's clock, from a loop of dependent integer adds (one cycle each on
 * x86-64 cores of the last decade): cycles per second = adds per second.
 *     gcc -O2 bench/tools/clock.c -o /tmp/clock && /tmp/clock
 * A busy or throttled host shows a lower figure; run it twice. */
#include <stdio.h>
#include <time.h>
int main(){ struct timespec a,b; unsigned long x=0, n=2000000000UL;
clock_gettime(CLOCK_MONOTONIC,&a);
for(unsigned long i=0;i<n;i++){ __asm__ volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0" : "+r"(x)); }
clock_gettime(CLOCK_MONOTONIC,&b);
double s=(b.tv_sec-a.tv_sec)+(b.tv_nsec-a.tv_nsec)*1e-9; printf("%.3f GHz (x=%lu)\n", 4.0*n/s/1e9, x); }
