/* The fused GRU kernel's entry points (gru_kernel.c), one declaration for the file that
 * defines them and for head_kernel.c's training step, which calls them. Arguments are
 * documented at their definitions. */
#ifndef SNAPFIT_GRU_KERNEL_H
#define SNAPFIT_GRU_KERNEL_H

int gru_forward(int N, int T, int H, int F, int K, const float *x, long sxn, long sxt,
                long sxf, const float *cwT, const float *cb, const float *wihT,
                const float *bih, const float *whT, const float *bhh, float *hs,
                float *hlast, float *rz, float *nn, float *ghn);
int gru_backward(int N, int T, int H, int F, int K, const float *dhs, const float *dhlast,
                 const float *whh, const float *wih, const float *hs, const float *rz,
                 const float *nn, const float *ghn, const float *x, long sxn, long sxt,
                 long sxf, const float *cwT, const float *cb, float *dwihT, float *dwhhT,
                 float *dbih, float *dbhh, float *dcwT, float *dcb, float *dx, long sdn,
                 long sdt, long sdf);
int gru_forward_gi(int N, int T, int H, const float *gi, long sgn, long sgt, const float *whT,
                   const float *bhh, float *hlast);

#endif
