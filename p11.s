	.file	"<string>"
	.section	.rodata.cst8,"aM",@progbits,8
	.p2align	3, 0x0
.LCPI0_0:
	.quad	0xbfe0000000000000
.LCPI0_2:
	.quad	0x4028000000000000
	.section	.rodata.cst4,"aM",@progbits,4
	.p2align	2, 0x0
.LCPI0_1:
	.long	0x7fffffff
.LCPI0_3:
	.long	0x3f000000
.LCPI0_4:
	.long	0x3f666666
	.section	.ltext,"axl",@progbits
	.globl	_ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE
	.p2align	4
	.type	_ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE,@function
_ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE:
	.cfi_startproc
	pushq	%rbp
	.cfi_def_cfa_offset 16
	pushq	%r15
	.cfi_def_cfa_offset 24
	pushq	%r14
	.cfi_def_cfa_offset 32
	pushq	%r13
	.cfi_def_cfa_offset 40
	pushq	%r12
	.cfi_def_cfa_offset 48
	pushq	%rbx
	.cfi_def_cfa_offset 56
	subq	$40, %rsp
	.cfi_def_cfa_offset 96
	.cfi_offset %rbx, -56
	.cfi_offset %r12, -48
	.cfi_offset %r13, -40
	.cfi_offset %r14, -32
	.cfi_offset %r15, -24
	.cfi_offset %rbp, -16
	movq	%rdi, 32(%rsp)
	movq	120(%rsp), %rdi
	movq	456(%rsp), %r12
	movq	400(%rsp), %r15
	movq	288(%rsp), %r14
	movq	232(%rsp), %rbp
	movq	176(%rsp), %r13
	movabsq	$NRT_incref, %rbx
	vmovss	%xmm4, 20(%rsp)
	vmovss	%xmm3, 16(%rsp)
	vmovss	%xmm2, 12(%rsp)
	vmovss	%xmm1, 4(%rsp)
	vmovss	%xmm0, 8(%rsp)
	movq	%rsi, 24(%rsp)
	callq	*%rbx
	movq	%r13, %rdi
	callq	*%rbx
	movq	%rbp, %rdi
	movq	152(%rsp), %rbp
	callq	*%rbx
	movq	%r14, %rdi
	callq	*%rbx
	movq	%r15, %rdi
	callq	*%rbx
	movq	%r12, %rdi
	callq	*%rbx
	movq	512(%rsp), %rdi
	callq	*%rbx
	movq	568(%rsp), %rdi
	callq	*%rbx
	vmovss	20(%rsp), %xmm9
	movq	(%rbp), %rax
	addq	$3, %rax
	cmpq	$5, %rax
	ja	.LBB0_29
	vmovss	12(%rsp), %xmm3
	vmovss	8(%rsp), %xmm4
	vmovss	16(%rsp), %xmm2
	vmovss	4(%rsp), %xmm5
	movq	96(%rsp), %rcx
	movq	488(%rsp), %rdx
	movq	432(%rsp), %rsi
	movq	320(%rsp), %r14
	movq	(%rsi), %rsi
	movq	(%rdx), %rdx
	vmulss	%xmm2, %xmm5, %xmm1
	vmulss	%xmm3, %xmm4, %xmm0
	vmulss	%xmm2, %xmm4, %xmm2
	vaddss	%xmm1, %xmm0, %xmm0
	vmulss	%xmm3, %xmm5, %xmm1
	vaddss	(%rcx), %xmm0, %xmm0
	vsubss	%xmm2, %xmm1, %xmm1
	vaddss	4(%rcx), %xmm1, %xmm1
	movl	$9, %ecx
	btq	%rax, %rcx
	vmovaps	%xmm0, %xmm2
	jb	.LBB0_3
	movl	$18, %ecx
	vmovaps	%xmm1, %xmm2
	btq	%rax, %rcx
	jb	.LBB0_3
	vmovaps	%xmm9, %xmm2
.LBB0_3:
	vmovss	(%r14), %xmm4
	movq	264(%rsp), %rcx
	movq	208(%rsp), %rax
	movq	%rsi, %r10
	subq	%rdx, %r10
	jle	.LBB0_4
	vxorps	%xmm3, %xmm3, %xmm3
	vucomiss	%xmm3, %xmm4
	jne	.LBB0_34
	jnp	.LBB0_33
.LBB0_34:
	vmulss	(%rax), %xmm2, %xmm3
	vaddss	(%rcx), %xmm3, %xmm3
	vdivss	%xmm4, %xmm3, %xmm5
	vcvtsi2sd	%rdx, %xmm15, %xmm3
	movabsq	$.LCPI0_0, %rdx
	vmulsd	(%rdx), %xmm3, %xmm6
	vcvtss2sd	%xmm5, %xmm5, %xmm5
	vsubsd	%xmm5, %xmm6, %xmm5
	vroundsd	$10, %xmm5, %xmm5, %xmm5
	vcvttsd2si	%xmm5, %rdx
	movq	%rdx, %rdi
	sarq	$63, %rdi
	andnq	%rdx, %rdi, %rdi
	cmpq	%rdi, %r10
	cmovlq	%r10, %rdi
	jmp	.LBB0_5
.LBB0_4:
	vcvtsi2sd	%rdx, %xmm15, %xmm3
	xorl	%edi, %edi
.LBB0_5:
	movq	600(%rsp), %r8
	movq	216(%rsp), %r11
	movq	272(%rsp), %r10
	movq	%rdi, %r12
	sarq	$63, %r12
	leaq	(%rax,%rdi,4), %r9
	leaq	(%rcx,%rdi,4), %r13
	movq	160(%rsp), %rdx
	movq	%r12, %rbx
	movq	%r12, %r15
	movq	%rdi, (%r8)
	andq	%r11, %rbx
	andq	%r10, %r15
	movabsq	$.LCPI0_1, %r8
	vmulss	(%r9,%rbx,4), %xmm2, %xmm2
	vaddss	(%r13,%r15,4), %xmm2, %xmm5
	vbroadcastss	(%r8), %xmm2
	movabsq	$.LCPI0_2, %r8
	vandps	%xmm2, %xmm4, %xmm7
	vcvtss2sd	%xmm7, %xmm7, %xmm7
	vandps	%xmm2, %xmm5, %xmm6
	vcvtss2sd	%xmm6, %xmm6, %xmm6
	vmulsd	%xmm7, %xmm3, %xmm3
	vaddsd	%xmm6, %xmm3, %xmm6
	vmovsd	(%r8), %xmm3
	vucomisd	%xmm6, %xmm3
	jbe	.LBB0_7
	movabsq	$.LCPI0_3, %r8
	movabsq	$.LCPI0_4, %r9
	andq	552(%rsp), %r12
	vaddss	(%r8), %xmm5, %xmm5
	vaddss	(%r9), %xmm4, %xmm4
	movq	544(%rsp), %r8
	leaq	(%r8,%rdi,4), %rdi
	vaddss	%xmm5, %xmm4, %xmm4
	vmovss	%xmm4, (%rdi,%r12,4)
.LBB0_7:
	movq	%rsi, %r15
	sarq	$63, %r15
	leaq	(%rbp,%rsi,8), %r8
	movq	%r15, %rdi
	andq	%rdx, %rdi
	movq	(%r8,%rdi,8), %r12
	addq	$3, %r12
	cmpq	$5, %r12
	ja	.LBB0_29
	movq	432(%rsp), %rdi
	movq	488(%rsp), %r8
	vmovaps	%xmm0, %xmm5
	movq	8(%rdi), %r13
	movq	8(%r8), %rbx
	movl	$9, %edi
	btq	%r12, %rdi
	jb	.LBB0_11
	movl	$18, %edi
	vmovaps	%xmm9, %xmm5
	btq	%r12, %rdi
	jae	.LBB0_11
	vmovaps	%xmm1, %xmm5
.LBB0_11:
	vmovss	4(%r14), %xmm4
	movq	%r13, %r12
	subq	%rbx, %r12
	jle	.LBB0_12
	vxorpd	%xmm6, %xmm6, %xmm6
	vucomiss	%xmm6, %xmm4
	jne	.LBB0_14
	jnp	.LBB0_33
.LBB0_14:
	leaq	(%rax,%rsi,4), %r9
	movq	%r15, %r8
	andq	%r11, %r15
	leaq	(%rcx,%rsi,4), %rdi
	andq	%r10, %r8
	vmulss	(%r9,%r15,4), %xmm5, %xmm6
	vaddss	(%rdi,%r8,4), %xmm6, %xmm6
	movabsq	$.LCPI0_0, %rdi
	vdivss	%xmm4, %xmm6, %xmm7
	vcvtsi2sd	%rbx, %xmm15, %xmm6
	vmulsd	(%rdi), %xmm6, %xmm8
	vcvtss2sd	%xmm7, %xmm7, %xmm7
	vsubsd	%xmm7, %xmm8, %xmm7
	vroundsd	$10, %xmm7, %xmm7, %xmm7
	vcvttsd2si	%xmm7, %rdi
	movq	%rdi, %r8
	sarq	$63, %r8
	andnq	%rdi, %r8, %r15
	cmpq	%r15, %r12
	cmovlq	%r12, %r15
	jmp	.LBB0_15
.LBB0_12:
	vcvtsi2sd	%rbx, %xmm15, %xmm6
	xorl	%r15d, %r15d
.LBB0_15:
	movq	600(%rsp), %rdi
	vandps	%xmm2, %xmm4, %xmm8
	vcvtss2sd	%xmm8, %xmm8, %xmm8
	vmulsd	%xmm6, %xmm8, %xmm6
	movq	%r15, 8(%rdi)
	addq	%rsi, %r15
	movq	%r15, %rbx
	sarq	$63, %rbx
	leaq	(%rax,%r15,4), %r12
	leaq	(%rcx,%r15,4), %r8
	movq	%rbx, %r9
	andq	%r11, %r9
	movq	%rbx, %rdi
	andq	%r10, %rdi
	vmulss	(%r12,%r9,4), %xmm5, %xmm5
	vaddss	(%r8,%rdi,4), %xmm5, %xmm5
	vandps	%xmm2, %xmm5, %xmm7
	vcvtss2sd	%xmm7, %xmm7, %xmm7
	vaddsd	%xmm7, %xmm6, %xmm6
	vucomisd	%xmm6, %xmm3
	jbe	.LBB0_17
	movabsq	$.LCPI0_3, %rdi
	movabsq	$.LCPI0_4, %r8
	andq	552(%rsp), %rbx
	vaddss	(%rdi), %xmm5, %xmm5
	vaddss	(%r8), %xmm4, %xmm4
	movq	544(%rsp), %rdi
	leaq	(%rdi,%r15,4), %rdi
	vaddss	%xmm5, %xmm4, %xmm4
	vmovss	%xmm4, (%rdi,%rbx,4)
.LBB0_17:
	addq	%rsi, %r13
	movq	%r13, %rsi
	sarq	$63, %rsi
	leaq	(%rbp,%r13,8), %rdi
	andq	%rsi, %rdx
	movq	(%rdi,%rdx,8), %rbx
	addq	$3, %rbx
	cmpq	$5, %rbx
	ja	.LBB0_29
	movq	432(%rsp), %rdx
	movq	488(%rsp), %rdi
	movq	16(%rdi), %r8
	movq	16(%rdx), %rdx
	movl	$9, %edi
	btq	%rbx, %rdi
	jb	.LBB0_21
	movl	$18, %edi
	vmovaps	%xmm9, %xmm0
	btq	%rbx, %rdi
	jae	.LBB0_21
	vmovaps	%xmm1, %xmm0
.LBB0_21:
	vmovss	8(%r14), %xmm1
	subq	%r8, %rdx
	jle	.LBB0_22
	vxorps	%xmm4, %xmm4, %xmm4
	vucomiss	%xmm4, %xmm1
	jne	.LBB0_24
	jnp	.LBB0_33
.LBB0_24:
	leaq	(%rax,%r13,4), %rbx
	movq	%rsi, %r9
	andq	%r11, %rsi
	leaq	(%rcx,%r13,4), %rdi
	andq	%r10, %r9
	vmulss	(%rbx,%rsi,4), %xmm0, %xmm4
	movabsq	$.LCPI0_0, %rsi
	vaddss	(%rdi,%r9,4), %xmm4, %xmm4
	vdivss	%xmm1, %xmm4, %xmm5
	vcvtsi2sd	%r8, %xmm15, %xmm4
	vmulsd	(%rsi), %xmm4, %xmm6
	vcvtss2sd	%xmm5, %xmm5, %xmm5
	vsubsd	%xmm5, %xmm6, %xmm5
	vroundsd	$10, %xmm5, %xmm5, %xmm5
	vcvttsd2si	%xmm5, %rsi
	movq	%rsi, %rdi
	sarq	$63, %rdi
	andnq	%rsi, %rdi, %rsi
	cmpq	%rsi, %rdx
	cmovlq	%rdx, %rsi
	jmp	.LBB0_25
.LBB0_29:
	movabsq	$.const.picklebuf.a832a7f8175c2530692ab82e581e246bf5646a28, %rax
.LBB0_30:
	movq	24(%rsp), %rcx
	movq	%rax, (%rcx)
	movl	$1, %eax
	jmp	.LBB0_28
.LBB0_22:
	vcvtsi2sd	%r8, %xmm15, %xmm4
	xorl	%esi, %esi
.LBB0_25:
	movq	600(%rsp), %rdx
	addq	%rsi, %r13
	movq	32(%rsp), %r15
	movq	568(%rsp), %r12
	movq	400(%rsp), %rbp
	movq	456(%rsp), %rdi
	leaq	(%rax,%r13,4), %rax
	leaq	(%rcx,%r13,4), %rcx
	movq	%rsi, 16(%rdx)
	movq	%r13, %rdx
	sarq	$63, %rdx
	andq	%rdx, %r11
	andq	%rdx, %r10
	vmulss	(%rax,%r11,4), %xmm0, %xmm0
	vaddss	(%rcx,%r10,4), %xmm0, %xmm0
	vandps	%xmm2, %xmm0, %xmm5
	vandps	%xmm2, %xmm1, %xmm2
	vcvtss2sd	%xmm2, %xmm2, %xmm2
	vcvtss2sd	%xmm5, %xmm5, %xmm5
	vmulsd	%xmm2, %xmm4, %xmm2
	vaddsd	%xmm5, %xmm2, %xmm2
	vucomisd	%xmm2, %xmm3
	jbe	.LBB0_27
	movabsq	$.LCPI0_3, %rax
	movabsq	$.LCPI0_4, %rcx
	andq	552(%rsp), %rdx
	vaddss	(%rax), %xmm0, %xmm0
	vaddss	(%rcx), %xmm1, %xmm1
	movq	544(%rsp), %rax
	leaq	(%rax,%r13,4), %rax
	vaddss	%xmm0, %xmm1, %xmm0
	vmovss	%xmm0, (%rax,%rdx,4)
.LBB0_27:
	movabsq	$NRT_decref, %rbx
	callq	*%rbx
	movq	288(%rsp), %rdi
	callq	*%rbx
	movq	120(%rsp), %rdi
	callq	*%rbx
	movq	232(%rsp), %rdi
	callq	*%rbx
	movq	176(%rsp), %rdi
	callq	*%rbx
	movq	512(%rsp), %rdi
	callq	*%rbx
	movq	%rbp, %rdi
	callq	*%rbx
	movq	%r12, %rdi
	callq	*%rbx
	xorl	%eax, %eax
	movq	$0, (%r15)
.LBB0_28:
	addq	$40, %rsp
	.cfi_def_cfa_offset 56
	popq	%rbx
	.cfi_def_cfa_offset 48
	popq	%r12
	.cfi_def_cfa_offset 40
	popq	%r13
	.cfi_def_cfa_offset 32
	popq	%r14
	.cfi_def_cfa_offset 24
	popq	%r15
	.cfi_def_cfa_offset 16
	popq	%rbp
	.cfi_def_cfa_offset 8
	retq
.LBB0_33:
	.cfi_def_cfa_offset 96
	movabsq	$.const.picklebuf.b28008a0f88bad5ff0f0243e84dab90cab19b366, %rax
	jmp	.LBB0_30
.Lfunc_end0:
	.size	_ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE, .Lfunc_end0-_ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE
	.cfi_endproc

	.globl	_ZN7cpython2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE
	.p2align	4
	.type	_ZN7cpython2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE,@function
_ZN7cpython2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE:
	.cfi_startproc
	pushq	%rbp
	.cfi_def_cfa_offset 16
	pushq	%r15
	.cfi_def_cfa_offset 24
	pushq	%r14
	.cfi_def_cfa_offset 32
	pushq	%r13
	.cfi_def_cfa_offset 40
	pushq	%r12
	.cfi_def_cfa_offset 48
	pushq	%rbx
	.cfi_def_cfa_offset 56
	subq	$920, %rsp
	.cfi_def_cfa_offset 976
	.cfi_offset %rbx, -56
	.cfi_offset %r12, -48
	.cfi_offset %r13, -40
	.cfi_offset %r14, -32
	.cfi_offset %r15, -24
	.cfi_offset %rbp, -16
	movq	%rsi, %rdi
	subq	$8, %rsp
	.cfi_adjust_cfa_offset 8
	leaq	208(%rsp), %r13
	xorl	%ebx, %ebx
	leaq	216(%rsp), %rbp
	leaq	224(%rsp), %r10
	leaq	232(%rsp), %r11
	leaq	240(%rsp), %r14
	leaq	248(%rsp), %r12
	leaq	256(%rsp), %r15
	movabsq	$.const.p11, %rsi
	movl	$11, %edx
	movl	$11, %ecx
	leaq	288(%rsp), %r8
	leaq	280(%rsp), %r9
	xorl	%eax, %eax
	pushq	%r13
	.cfi_adjust_cfa_offset 8
	pushq	%rbp
	.cfi_adjust_cfa_offset 8
	pushq	%r10
	.cfi_adjust_cfa_offset 8
	pushq	%r11
	.cfi_adjust_cfa_offset 8
	pushq	%r14
	.cfi_adjust_cfa_offset 8
	pushq	%r12
	.cfi_adjust_cfa_offset 8
	pushq	%r15
	.cfi_adjust_cfa_offset 8
	leaq	320(%rsp), %r10
	pushq	%r10
	.cfi_adjust_cfa_offset 8
	leaq	336(%rsp), %r10
	pushq	%r10
	.cfi_adjust_cfa_offset 8
	movabsq	$PyArg_UnpackTuple, %r10
	callq	*%r10
	addq	$80, %rsp
	.cfi_adjust_cfa_offset -80
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 800(%rsp)
	vmovups	%ymm0, 480(%rsp)
	vmovups	%ymm0, 416(%rsp)
	vmovups	%ymm0, 352(%rsp)
	vmovups	%ymm0, 736(%rsp)
	vmovups	%ymm0, 864(%rsp)
	vmovups	%ymm0, 672(%rsp)
	vmovups	%ymm0, 632(%rsp)
	vmovups	%ymm0, 312(%rsp)
	vmovups	%ymm0, 568(%rsp)
	vmovups	%ymm0, 824(%rsp)
	vmovups	%ymm0, 504(%rsp)
	vmovups	%ymm0, 440(%rsp)
	vmovups	%ymm0, 376(%rsp)
	vmovups	%ymm0, 760(%rsp)
	vmovups	%ymm0, 888(%rsp)
	vmovups	%ymm0, 696(%rsp)
	vmovups	%ymm0, 608(%rsp)
	vmovups	%ymm0, 288(%rsp)
	vmovups	%ymm0, 544(%rsp)
	movq	$0, 192(%rsp)
	movq	$0, 88(%rsp)
	testl	%eax, %eax
	je	.LBB1_30
	movabsq	$_ZN08NumbaEnv2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE, %rax
	cmpq	$0, (%rax)
	je	.LBB1_34
	movq	280(%rsp), %rdi
	movabsq	$PyNumber_Float, %r14
	vzeroupper
	callq	*%r14
	movabsq	$PyFloat_AsDouble, %r15
	movq	%rax, %rdi
	movq	%rax, %rbx
	callq	*%r15
	movabsq	$Py_DecRef, %r12
	movq	%rbx, %rdi
	vmovsd	%xmm0, 48(%rsp)
	callq	*%r12
	movabsq	$PyErr_Occurred, %r13
	callq	*%r13
	testq	%rax, %rax
	jne	.LBB1_35
	movq	272(%rsp), %rdi
	callq	*%r14
	movq	%rax, %rdi
	movq	%rax, %rbx
	callq	*%r15
	movq	%rbx, %rdi
	vmovsd	%xmm0, 40(%rsp)
	callq	*%r12
	callq	*%r13
	testq	%rax, %rax
	jne	.LBB1_35
	movq	264(%rsp), %rdi
	callq	*%r14
	movq	%rax, %rdi
	movq	%rax, %rbx
	callq	*%r15
	movq	%rbx, %rdi
	vmovsd	%xmm0, 32(%rsp)
	callq	*%r12
	callq	*%r13
	testq	%rax, %rax
	jne	.LBB1_35
	movq	256(%rsp), %rdi
	callq	*%r14
	movq	%rax, %rdi
	movq	%rax, %rbx
	callq	*%r15
	movq	%rbx, %rdi
	vmovsd	%xmm0, 184(%rsp)
	callq	*%r12
	callq	*%r13
	testq	%rax, %rax
	jne	.LBB1_35
	movq	248(%rsp), %rdi
	callq	*%r14
	movq	%rax, %rdi
	movq	%rax, %rbx
	callq	*%r15
	movq	%rbx, %rdi
	vmovsd	%xmm0, 176(%rsp)
	callq	*%r12
	callq	*%r13
	testq	%rax, %rax
	jne	.LBB1_35
	movq	240(%rsp), %rdi
	movabsq	$NRT_adapt_ndarray_from_python, %r12
	leaq	800(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 800(%rsp)
	vmovups	%ymm0, 824(%rsp)
	vzeroupper
	callq	*%r12
	testl	%eax, %eax
	jne	.LBB1_40
	cmpq	$4, 824(%rsp)
	jne	.LBB1_40
	movq	832(%rsp), %rax
	movq	232(%rsp), %rbp
	movq	800(%rsp), %r15
	movq	%rax, 168(%rsp)
	movabsq	$PyTuple_Size, %rax
	movq	%rbp, %rdi
	callq	*%rax
	cmpq	$5, %rax
	setne	%bl
	jne	.LBB1_46
.LBB1_10:
	movabsq	$PyTuple_GetItem, %r14
	movq	%rbp, %rdi
	xorl	%esi, %esi
	callq	*%r14
	leaq	480(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 480(%rsp)
	movq	%rax, %rdi
	vmovups	%ymm0, 504(%rsp)
	vzeroupper
	callq	*%r12
	testl	%eax, %eax
	jne	.LBB1_42
	cmpq	$8, 504(%rsp)
	jne	.LBB1_42
.LBB1_12:
	movq	512(%rsp), %rax
	movq	520(%rsp), %rcx
	movq	480(%rsp), %r13
	movl	$1, %esi
	movq	%rbp, %rdi
	movq	%rax, 160(%rsp)
	movq	%rcx, 152(%rsp)
	callq	*%r14
	leaq	416(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 416(%rsp)
	movq	%rax, %rdi
	vmovups	%ymm0, 440(%rsp)
	vzeroupper
	callq	*%r12
	testl	%eax, %eax
	jne	.LBB1_43
	cmpq	$4, 440(%rsp)
	jne	.LBB1_43
.LBB1_14:
	movq	416(%rsp), %rax
	movq	448(%rsp), %rdx
	movq	456(%rsp), %rcx
	movl	$2, %esi
	movq	%rbp, %rdi
	movq	%rax, 16(%rsp)
	movq	%rdx, 144(%rsp)
	movq	%rcx, 136(%rsp)
	callq	*%r14
	leaq	352(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 352(%rsp)
	movq	%rax, %rdi
	vmovups	%ymm0, 376(%rsp)
	vzeroupper
	callq	*%r12
	testl	%eax, %eax
	jne	.LBB1_44
	cmpq	$4, 376(%rsp)
	jne	.LBB1_44
.LBB1_16:
	movq	352(%rsp), %rax
	movq	384(%rsp), %rdx
	movq	392(%rsp), %rcx
	movl	$3, %esi
	movq	%rbp, %rdi
	movq	%rax, 8(%rsp)
	movq	%rdx, 128(%rsp)
	movq	%rcx, 120(%rsp)
	callq	*%r14
	leaq	736(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 736(%rsp)
	movq	%rax, %rdi
	vmovups	%ymm0, 760(%rsp)
	vzeroupper
	callq	*%r12
	testl	%eax, %eax
	jne	.LBB1_45
	cmpq	$4, 760(%rsp)
	jne	.LBB1_45
.LBB1_18:
	movq	736(%rsp), %rax
	movq	768(%rsp), %rcx
	movl	$4, %esi
	movq	%rbp, %rdi
	movq	%rax, 80(%rsp)
	movq	%rcx, 112(%rsp)
	callq	*%r14
	leaq	864(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 864(%rsp)
	movq	%rax, %rdi
	vmovups	%ymm0, 888(%rsp)
	vzeroupper
	callq	*%r12
	cmpq	$4, 888(%rsp)
	setne	%cl
	testl	%eax, %eax
	setne	%bpl
	orb	%cl, %bpl
	cmpb	$1, %bpl
	je	.LBB1_47
	orb	%bpl, %bl
	jne	.LBB1_55
.LBB1_20:
	movq	864(%rsp), %rax
	movq	224(%rsp), %rdi
	leaq	672(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 672(%rsp)
	vmovups	%ymm0, 696(%rsp)
	movq	%rax, 72(%rsp)
	vzeroupper
	callq	*%r12
	testl	%eax, %eax
	jne	.LBB1_48
	cmpq	$8, 696(%rsp)
	jne	.LBB1_48
	movq	216(%rsp), %rdi
	movq	%r13, 24(%rsp)
	movq	672(%rsp), %rbx
	movq	704(%rsp), %r13
	leaq	608(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 608(%rsp)
	vmovups	%ymm0, 632(%rsp)
	vzeroupper
	callq	*%r12
	testl	%eax, %eax
	jne	.LBB1_49
	cmpq	$8, 632(%rsp)
	jne	.LBB1_49
	movq	208(%rsp), %rdi
	movq	%r15, 64(%rsp)
	movq	608(%rsp), %r14
	movq	640(%rsp), %r15
	leaq	288(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 288(%rsp)
	vmovups	%ymm0, 312(%rsp)
	vzeroupper
	callq	*%r12
	testl	%eax, %eax
	jne	.LBB1_50
	cmpq	$4, 312(%rsp)
	jne	.LBB1_50
	movq	200(%rsp), %rdi
	movq	%r12, %rax
	movq	%r14, %r12
	movq	%rbx, 56(%rsp)
	movq	288(%rsp), %rbp
	movq	320(%rsp), %rbx
	movq	328(%rsp), %r14
	leaq	544(%rsp), %rsi
	vxorps	%xmm0, %xmm0, %xmm0
	vmovups	%ymm0, 544(%rsp)
	vmovups	%ymm0, 568(%rsp)
	vzeroupper
	callq	*%rax
	testl	%eax, %eax
	jne	.LBB1_51
	cmpq	$8, 568(%rsp)
	jne	.LBB1_51
	vmovsd	48(%rsp), %xmm0
	vmovsd	40(%rsp), %xmm1
	vmovsd	32(%rsp), %xmm2
	vmovsd	184(%rsp), %xmm3
	vmovsd	176(%rsp), %xmm4
	movq	544(%rsp), %rcx
	movq	576(%rsp), %rax
	movq	%rcx, 48(%rsp)
	vcvtsd2ss	%xmm0, %xmm0, %xmm0
	vcvtsd2ss	%xmm1, %xmm1, %xmm1
	vcvtsd2ss	%xmm2, %xmm2, %xmm2
	vcvtsd2ss	%xmm3, %xmm3, %xmm3
	vcvtsd2ss	%xmm4, %xmm4, %xmm4
	subq	$528, %rsp
	.cfi_adjust_cfa_offset 528
	movq	640(%rsp), %rdi
	movq	648(%rsp), %rsi
	movq	%r14, 456(%rsp)
	movq	%rbx, 448(%rsp)
	movq	%r15, 392(%rsp)
	movq	584(%rsp), %r15
	movq	544(%rsp), %r14
	movq	552(%rsp), %rbx
	movq	%rbp, 632(%rsp)
	movq	%rbp, 416(%rsp)
	movq	536(%rsp), %rbp
	movq	%r12, 624(%rsp)
	movq	%r12, 360(%rsp)
	movq	608(%rsp), %r12
	movq	%rax, 504(%rsp)
	movabsq	$_ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE, %rax
	movq	%r13, 336(%rsp)
	movq	%rcx, 472(%rsp)
	movq	%rdi, 224(%rsp)
	movq	%rsi, 176(%rsp)
	movq	656(%rsp), %rdi
	movq	664(%rsp), %rsi
	movq	%r15, 304(%rsp)
	movq	%r12, 192(%rsp)
	movq	%rbp, 136(%rsp)
	movq	%r14, 80(%rsp)
	movq	%rbx, 24(%rsp)
	movq	%rdi, 168(%rsp)
	movq	%rsi, 120(%rsp)
	movq	672(%rsp), %rdi
	movq	680(%rsp), %rsi
	movq	%rdi, 112(%rsp)
	movq	%rsi, 64(%rsp)
	movq	688(%rsp), %rdi
	movq	696(%rsp), %rsi
	movq	%rdi, 56(%rsp)
	movq	%rsi, (%rsp)
	leaq	720(%rsp), %rdi
	leaq	616(%rsp), %rsi
	callq	*%rax
	addq	$528, %rsp
	.cfi_adjust_cfa_offset -528
	movq	88(%rsp), %rcx
	movq	64(%rsp), %rdi
	movabsq	$NRT_decref, %r13
	movl	%eax, 40(%rsp)
	movq	%rcx, 32(%rsp)
	callq	*%r13
	movq	%rbx, %rdi
	callq	*%r13
	movq	%r14, %rdi
	callq	*%r13
	movq	%rbp, %rdi
	callq	*%r13
	movq	%r12, %rdi
	callq	*%r13
	movq	72(%rsp), %rdi
	callq	*%r13
	movq	%r15, %rdi
	callq	*%r13
	movq	96(%rsp), %rdi
	callq	*%r13
	movq	104(%rsp), %rdi
	callq	*%r13
	movq	48(%rsp), %rdi
	callq	*%r13
	cmpl	$0, 40(%rsp)
	jne	.LBB1_31
	movabsq	$_Py_NoneStruct, %rbx
	movabsq	$Py_IncRef, %rax
	movq	%rbx, %rdi
	callq	*%rax
.LBB1_30:
	movq	%rbx, %rax
	addq	$920, %rsp
	.cfi_def_cfa_offset 56
	popq	%rbx
	.cfi_def_cfa_offset 48
	popq	%r12
	.cfi_def_cfa_offset 40
	popq	%r13
	.cfi_def_cfa_offset 32
	popq	%r14
	.cfi_def_cfa_offset 24
	popq	%r15
	.cfi_def_cfa_offset 16
	popq	%rbp
	.cfi_def_cfa_offset 8
	vzeroupper
	retq
.LBB1_31:
	.cfi_def_cfa_offset 976
	movabsq	$PyErr_Clear, %rax
	callq	*%rax
	movq	32(%rsp), %r14
	movl	8(%r14), %esi
	movq	(%r14), %rdi
	cmpl	$0, 32(%r14)
	jle	.LBB1_56
	movslq	%esi, %rsi
	movabsq	$PyBytes_FromStringAndSize, %rax
	callq	*%rax
	movq	16(%r14), %rdi
	movq	%rax, %rbx
	callq	*24(%r14)
	testq	%rax, %rax
	je	.LBB1_61
	movabsq	$numba_runtime_build_excinfo_struct, %rcx
	movq	%rbx, %rdi
	movq	%rax, %rsi
	callq	*%rcx
	movabsq	$NRT_Free, %r15
	movq	%r14, %rdi
	movq	%rax, %rbx
	callq	*%r15
	jmp	.LBB1_57
.LBB1_34:
	movabsq	$PyExc_RuntimeError, %rdi
	movabsq	$".const.missing Environment: _ZN08NumbaEnv2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE", %rsi
	jmp	.LBB1_41
.LBB1_40:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
.LBB1_41:
	movabsq	$PyErr_SetString, %rax
	vzeroupper
	callq	*%rax
	xorl	%ebx, %ebx
	jmp	.LBB1_30
.LBB1_42:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	movb	$1, %bl
	jmp	.LBB1_12
.LBB1_43:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	movb	$1, %bl
	jmp	.LBB1_14
.LBB1_44:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	movb	$1, %bl
	jmp	.LBB1_16
.LBB1_45:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	movb	$1, %bl
	jmp	.LBB1_18
.LBB1_46:
	movabsq	$PyExc_ValueError, %rdi
	movabsq	$".const.size mismatch for tuple, expected 5 element(s) but got %zd", %rsi
	movabsq	$PyErr_Format, %rcx
	movq	%rax, %rdx
	xorl	%eax, %eax
	callq	*%rcx
	jmp	.LBB1_10
.LBB1_47:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	orb	%bpl, %bl
	je	.LBB1_20
	jmp	.LBB1_55
.LBB1_48:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	movq	16(%rsp), %r14
	movq	8(%rsp), %r12
	jmp	.LBB1_54
.LBB1_49:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	jmp	.LBB1_53
.LBB1_50:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	jmp	.LBB1_52
.LBB1_51:
	movabsq	$PyExc_TypeError, %rdi
	movabsq	$".const.can't unbox array from PyObject into native value.  The object maybe of a different type", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	movabsq	$NRT_decref, %rax
	movq	%rbp, %rdi
	callq	*%rax
	movq	56(%rsp), %rbx
	movq	%r12, %r14
.LBB1_52:
	movabsq	$NRT_decref, %rax
	movq	%r14, %rdi
	callq	*%rax
	movq	64(%rsp), %r15
.LBB1_53:
	movq	24(%rsp), %r13
	movq	16(%rsp), %r14
	movq	8(%rsp), %r12
	movabsq	$NRT_decref, %rax
	movq	%rbx, %rdi
	callq	*%rax
.LBB1_54:
	movabsq	$NRT_decref, %rbx
	movq	%r13, %rdi
	callq	*%rbx
	movq	%r14, %rdi
	callq	*%rbx
	movq	%r12, %rdi
	callq	*%rbx
	movq	80(%rsp), %rdi
	callq	*%rbx
	movq	72(%rsp), %rdi
	callq	*%rbx
.LBB1_55:
	movabsq	$NRT_decref, %rax
	movq	%r15, %rdi
	jmp	.LBB1_59
.LBB1_56:
	movq	16(%r14), %rdx
	movabsq	$numba_unpickle, %rax
	callq	*%rax
	movq	%rax, %rbx
.LBB1_57:
	testq	%rbx, %rbx
	je	.LBB1_35
	movabsq	$numba_do_raise, %rax
	movq	%rbx, %rdi
.LBB1_59:
	callq	*%rax
.LBB1_35:
	xorl	%ebx, %ebx
	jmp	.LBB1_30
.LBB1_61:
	movabsq	$PyExc_RuntimeError, %rdi
	movabsq	$".const.Error creating Python tuple from runtime exception arguments", %rsi
	jmp	.LBB1_41
.Lfunc_end1:
	.size	_ZN7cpython2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE, .Lfunc_end1-_ZN7cpython2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE
	.cfi_endproc

	.globl	cfunc._ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE
	.p2align	4
	.type	cfunc._ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE,@function
cfunc._ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE:
	.cfi_startproc
	pushq	%r15
	.cfi_def_cfa_offset 16
	pushq	%r14
	.cfi_def_cfa_offset 24
	pushq	%r12
	.cfi_def_cfa_offset 32
	pushq	%rbx
	.cfi_def_cfa_offset 40
	subq	$552, %rsp
	.cfi_def_cfa_offset 592
	.cfi_offset %rbx, -40
	.cfi_offset %r12, -32
	.cfi_offset %r14, -24
	.cfi_offset %r15, -16
	vmovups	632(%rsp), %xmm5
	vmovaps	688(%rsp), %xmm6
	vmovups	744(%rsp), %xmm7
	vmovaps	1024(%rsp), %xmm8
	movq	1048(%rsp), %r15
	movq	1080(%rsp), %r12
	movq	600(%rsp), %rax
	movq	656(%rsp), %rcx
	movq	712(%rsp), %rdx
	movq	768(%rsp), %rsi
	movq	800(%rsp), %rdi
	movq	880(%rsp), %r9
	movq	912(%rsp), %r10
	movq	936(%rsp), %r11
	movq	968(%rsp), %rbx
	movq	992(%rsp), %r14
	movq	$0, 544(%rsp)
	movq	$0, 536(%rsp)
	movq	%r12, 504(%rsp)
	movq	%r15, 472(%rsp)
	vmovups	%xmm8, 448(%rsp)
	movq	%rdi, 224(%rsp)
	movq	%rsi, 192(%rsp)
	movq	%r14, 416(%rsp)
	movq	%rbx, 392(%rsp)
	movq	%r11, 360(%rsp)
	movq	%r10, 336(%rsp)
	movq	%r9, 304(%rsp)
	vmovups	%xmm7, 168(%rsp)
	movq	%rdx, 136(%rsp)
	vmovups	%xmm6, 112(%rsp)
	movq	%rcx, 80(%rsp)
	vmovups	%xmm5, 56(%rsp)
	movq	%rax, 24(%rsp)
	movabsq	$_ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE, %rax
	leaq	544(%rsp), %rdi
	leaq	536(%rsp), %rsi
	movq	%r8, (%rsp)
	callq	*%rax
	movl	%eax, %ecx
	movq	536(%rsp), %rbx
	movq	544(%rsp), %rax
	movl	$0, 532(%rsp)
	testl	%ecx, %ecx
	jne	.LBB2_1
.LBB2_7:
	addq	$552, %rsp
	.cfi_def_cfa_offset 40
	popq	%rbx
	.cfi_def_cfa_offset 32
	popq	%r12
	.cfi_def_cfa_offset 24
	popq	%r14
	.cfi_def_cfa_offset 16
	popq	%r15
	.cfi_def_cfa_offset 8
	retq
.LBB2_1:
	.cfi_def_cfa_offset 592
	movabsq	$numba_gil_ensure, %r14
	leaq	532(%rsp), %rdi
	movq	%rax, %r15
	callq	*%r14
	movabsq	$PyErr_Clear, %rax
	callq	*%rax
	movl	8(%rbx), %esi
	movq	(%rbx), %rdi
	cmpl	$0, 32(%rbx)
	jle	.LBB2_4
	movslq	%esi, %rsi
	movabsq	$PyBytes_FromStringAndSize, %rax
	callq	*%rax
	movq	16(%rbx), %rdi
	movq	%rax, %r14
	callq	*24(%rbx)
	testq	%rax, %rax
	je	.LBB2_3
	movabsq	$numba_runtime_build_excinfo_struct, %rcx
	movq	%r14, %rdi
	movq	%rax, %rsi
	callq	*%rcx
	movabsq	$NRT_Free, %r12
	movq	%rbx, %rdi
	movq	%rax, %r14
	callq	*%r12
	jmp	.LBB2_5
.LBB2_4:
	movq	16(%rbx), %rdx
	movabsq	$numba_unpickle, %rax
	callq	*%rax
	movq	%rax, %r14
.LBB2_5:
	testq	%r14, %r14
	je	.LBB2_6
	movabsq	$numba_do_raise, %rax
	movq	%r14, %rdi
	callq	*%rax
.LBB2_6:
	movabsq	$".const.<numba.core.cpu.CPUContext>", %rdi
	movabsq	$PyUnicode_FromString, %rax
	callq	*%rax
	movabsq	$PyErr_WriteUnraisable, %r14
	movq	%rax, %rbx
	movq	%rbx, %rdi
	callq	*%r14
	movabsq	$Py_DecRef, %rax
	movq	%rbx, %rdi
	callq	*%rax
	movabsq	$numba_gil_release, %rax
	leaq	532(%rsp), %rdi
	callq	*%rax
	movq	%r15, %rax
	jmp	.LBB2_7
.LBB2_3:
	movabsq	$PyExc_RuntimeError, %rdi
	movabsq	$".const.Error creating Python tuple from runtime exception arguments.1", %rsi
	movabsq	$PyErr_SetString, %rax
	callq	*%rax
	xorl	%eax, %eax
	jmp	.LBB2_7
.Lfunc_end2:
	.size	cfunc._ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE, .Lfunc_end2-cfunc._ZN2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE
	.cfi_endproc

	.weak	NRT_incref
	.p2align	4
	.type	NRT_incref,@function
NRT_incref:
	testq	%rdi, %rdi
	je	.LBB3_2
	lock		incq	(%rdi)
.LBB3_2:
	retq
.Lfunc_end3:
	.size	NRT_incref, .Lfunc_end3-NRT_incref

	.weak	NRT_decref
	.p2align	4
	.type	NRT_decref,@function
NRT_decref:
	.cfi_startproc
	testq	%rdi, %rdi
	je	.LBB4_2
	#MEMBARRIER
	lock		decq	(%rdi)
	je	.LBB4_3
.LBB4_2:
	retq
.LBB4_3:
	movabsq	$NRT_MemInfo_call_dtor, %rax
	#MEMBARRIER
	jmpq	*%rax
.Lfunc_end4:
	.size	NRT_decref, .Lfunc_end4-NRT_decref
	.cfi_endproc

	.type	.const.pickledata.a832a7f8175c2530692ab82e581e246bf5646a28,@object
	.section	.lrodata,"al",@progbits
	.p2align	4, 0x0
.const.pickledata.a832a7f8175c2530692ab82e581e246bf5646a28:
	.ascii	"\200\004\225;\000\000\000\000\000\000\000\214\bbuiltins\224\214\nIndexError\224\223\224\214\030tuple index out of range\224\205\224N\207\224."
	.size	.const.pickledata.a832a7f8175c2530692ab82e581e246bf5646a28, 70

	.type	.const.pickledata.a832a7f8175c2530692ab82e581e246bf5646a28.sha1,@object
	.p2align	4, 0x0
.const.pickledata.a832a7f8175c2530692ab82e581e246bf5646a28.sha1:
	.ascii	"\2502\247\370\027\\%0i*\270.X\036$k\365dj("
	.size	.const.pickledata.a832a7f8175c2530692ab82e581e246bf5646a28.sha1, 20

	.type	.const.picklebuf.a832a7f8175c2530692ab82e581e246bf5646a28,@object
	.p2align	4, 0x0
.const.picklebuf.a832a7f8175c2530692ab82e581e246bf5646a28:
	.quad	.const.pickledata.a832a7f8175c2530692ab82e581e246bf5646a28
	.long	70
	.zero	4
	.quad	.const.pickledata.a832a7f8175c2530692ab82e581e246bf5646a28.sha1
	.quad	0
	.long	0
	.zero	4
	.size	.const.picklebuf.a832a7f8175c2530692ab82e581e246bf5646a28, 40

	.type	.const.pickledata.b28008a0f88bad5ff0f0243e84dab90cab19b366,@object
	.p2align	4, 0x0
.const.pickledata.b28008a0f88bad5ff0f0243e84dab90cab19b366:
	.ascii	"\200\004\225:\000\000\000\000\000\000\000\214\bbuiltins\224\214\021ZeroDivisionError\224\223\224\214\020division by zero\224\205\224N\207\224."
	.size	.const.pickledata.b28008a0f88bad5ff0f0243e84dab90cab19b366, 69

	.type	.const.pickledata.b28008a0f88bad5ff0f0243e84dab90cab19b366.sha1,@object
	.p2align	4, 0x0
.const.pickledata.b28008a0f88bad5ff0f0243e84dab90cab19b366.sha1:
	.ascii	"\262\200\b\240\370\213\255_\360\360$>\204\332\271\f\253\031\263f"
	.size	.const.pickledata.b28008a0f88bad5ff0f0243e84dab90cab19b366.sha1, 20

	.type	.const.picklebuf.b28008a0f88bad5ff0f0243e84dab90cab19b366,@object
	.p2align	4, 0x0
.const.picklebuf.b28008a0f88bad5ff0f0243e84dab90cab19b366:
	.quad	.const.pickledata.b28008a0f88bad5ff0f0243e84dab90cab19b366
	.long	69
	.zero	4
	.quad	.const.pickledata.b28008a0f88bad5ff0f0243e84dab90cab19b366.sha1
	.quad	0
	.long	0
	.zero	4
	.size	.const.picklebuf.b28008a0f88bad5ff0f0243e84dab90cab19b366, 40

	.type	.const.p11,@object
.const.p11:
	.asciz	"p11"
	.size	.const.p11, 4

	.type	_ZN08NumbaEnv2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE,@object
	.comm	_ZN08NumbaEnv2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE,8,8
	.type	".const.missing Environment: _ZN08NumbaEnv2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE",@object
	.p2align	4, 0x0
".const.missing Environment: _ZN08NumbaEnv2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE":
	.asciz	"missing Environment: _ZN08NumbaEnv2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE"
	.size	".const.missing Environment: _ZN08NumbaEnv2pv3p11B2v1B38c8tJTIeFIjxB2IKSgI4CrvQClQZ6FczSBAA_3dEfffff5ArrayIfLi1E1C7mutable7alignedE5TupleI5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedEE5ArrayIxLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE5ArrayIfLi1E1C7mutable7alignedE5ArrayIxLi1E1C7mutable7alignedE", 411

	.type	".const.can't unbox array from PyObject into native value.  The object maybe of a different type",@object
	.p2align	4, 0x0
".const.can't unbox array from PyObject into native value.  The object maybe of a different type":
	.asciz	"can't unbox array from PyObject into native value.  The object maybe of a different type"
	.size	".const.can't unbox array from PyObject into native value.  The object maybe of a different type", 89

	.type	".const.size mismatch for tuple, expected 5 element(s) but got %zd",@object
	.p2align	4, 0x0
".const.size mismatch for tuple, expected 5 element(s) but got %zd":
	.asciz	"size mismatch for tuple, expected 5 element(s) but got %zd"
	.size	".const.size mismatch for tuple, expected 5 element(s) but got %zd", 59

	.type	".const.Error creating Python tuple from runtime exception arguments",@object
	.p2align	4, 0x0
".const.Error creating Python tuple from runtime exception arguments":
	.asciz	"Error creating Python tuple from runtime exception arguments"
	.size	".const.Error creating Python tuple from runtime exception arguments", 61

	.type	".const.Error creating Python tuple from runtime exception arguments.1",@object
	.p2align	4, 0x0
".const.Error creating Python tuple from runtime exception arguments.1":
	.asciz	"Error creating Python tuple from runtime exception arguments"
	.size	".const.Error creating Python tuple from runtime exception arguments.1", 61

	.type	".const.<numba.core.cpu.CPUContext>",@object
	.p2align	4, 0x0
".const.<numba.core.cpu.CPUContext>":
	.asciz	"<numba.core.cpu.CPUContext>"
	.size	".const.<numba.core.cpu.CPUContext>", 28

	.type	_ZN08NumbaEnv5numba7cpython8builtins6ol_int12_3clocals_3e4implB2v2B42c8tJTIeFIjxB2IKSgI4CrvQClcaMQ5hEEUSJJgA_3dEx,@object
	.comm	_ZN08NumbaEnv5numba7cpython8builtins6ol_int12_3clocals_3e4implB2v2B42c8tJTIeFIjxB2IKSgI4CrvQClcaMQ5hEEUSJJgA_3dEx,8,8
	.type	_ZN08NumbaEnv5numba7cpython8builtins6ol_max12_3clocals_3e4implB2v3B42c8tJTIeFIjxB2IKSgI4CrvQClcaMQ5hEEUSJJgA_3dE15StarArgUniTupleIxLi2EE,@object
	.comm	_ZN08NumbaEnv5numba7cpython8builtins6ol_max12_3clocals_3e4implB2v3B42c8tJTIeFIjxB2IKSgI4CrvQClcaMQ5hEEUSJJgA_3dE15StarArgUniTupleIxLi2EE,8,8
	.type	_ZN08NumbaEnv5numba7cpython8builtins6ol_min12_3clocals_3e4implB2v4B42c8tJTIeFIjxB2IKSgI4CrvQClcaMQ5hEEUSJJgA_3dE15StarArgUniTupleIxLi2EE,@object
	.comm	_ZN08NumbaEnv5numba7cpython8builtins6ol_min12_3clocals_3e4implB2v4B42c8tJTIeFIjxB2IKSgI4CrvQClcaMQ5hEEUSJJgA_3dE15StarArgUniTupleIxLi2EE,8,8
	.section	".note.GNU-stack","",@progbits
