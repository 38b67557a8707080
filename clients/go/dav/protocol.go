// Package dav is a client of Dav's device server (docs/protocol.md): UDP datagrams of a
// 24-byte little-endian header, a payload and, when the server has a shared secret, an
// HMAC-SHA256 tag.
package dav

import (
	"crypto/hmac"
	"crypto/sha256"
	"encoding/binary"
	"errors"
	"fmt"
	"math"
)

// Message types.
const (
	Hello     = 1
	Welcome   = 2
	Bye       = 3
	List      = 4
	Devices   = 5
	Open      = 6
	Close     = 7
	Command   = 8
	Data      = 9
	Subscribe = 10
	Read      = 11
	Ping      = 12
	Pong      = 13
	OK        = 14
	Error     = 15
)

// Modes of receiving data, and access to a device.
const (
	ModeAll  = 0
	ModeNew  = 1
	ModePull = 2

	AccessRead  = 1
	AccessWrite = 2
)

const (
	headerSize    = 24
	tagSize       = 32
	version       = 1
	authenticated = 1
	// MaxDatagram is the largest datagram either side sends or accepts.
	MaxDatagram = 60000
)

// Header is a datagram's header.
type Header struct {
	Type   uint8
	Flags  uint16
	Client uint32
	Seq    uint32
	Stamp  uint64
}

// Pack builds a datagram; with a secret it carries an HMAC-SHA256 tag.
func Pack(h Header, payload []byte, secret []byte) ([]byte, error) {
	if headerSize+len(payload)+tagSize > MaxDatagram {
		return nil, fmt.Errorf("payload of %d bytes exceeds a datagram", len(payload))
	}
	flags := h.Flags
	if secret != nil {
		flags |= authenticated
	}
	b := make([]byte, headerSize, headerSize+len(payload)+tagSize)
	b[0], b[1], b[2], b[3] = 'D', 'V', version, h.Type
	binary.LittleEndian.PutUint16(b[4:], flags)
	binary.LittleEndian.PutUint32(b[6:], h.Client)
	binary.LittleEndian.PutUint32(b[10:], h.Seq)
	binary.LittleEndian.PutUint64(b[14:], h.Stamp)
	binary.LittleEndian.PutUint16(b[22:], uint16(len(payload)))
	b = append(b, payload...)
	if secret != nil {
		mac := hmac.New(sha256.New, secret)
		mac.Write(b)
		b = mac.Sum(b)
	}
	return b, nil
}

// Unpack checks a datagram and returns its header and payload.
func Unpack(b []byte, secret []byte) (Header, []byte, error) {
	var h Header
	if len(b) < headerSize {
		return h, nil, errors.New("datagram shorter than a header")
	}
	if b[0] != 'D' || b[1] != 'V' || b[2] != version {
		return h, nil, errors.New("bad magic or version")
	}
	h.Type = b[3]
	h.Flags = binary.LittleEndian.Uint16(b[4:])
	h.Client = binary.LittleEndian.Uint32(b[6:])
	h.Seq = binary.LittleEndian.Uint32(b[10:])
	h.Stamp = binary.LittleEndian.Uint64(b[14:])
	end := headerSize + int(binary.LittleEndian.Uint16(b[22:]))
	tagged := h.Flags&authenticated != 0
	want := end
	if tagged {
		want += tagSize
	}
	if len(b) != want {
		return h, nil, errors.New("length field does not match the datagram")
	}
	if secret != nil {
		if !tagged {
			return h, nil, errors.New("datagram carries no tag")
		}
		mac := hmac.New(sha256.New, secret)
		mac.Write(b[:end])
		if !hmac.Equal(mac.Sum(nil), b[end:]) {
			return h, nil, errors.New("tag does not match")
		}
	}
	return h, b[headerSize:end], nil
}

// Writer builds a payload.
type Writer struct{ B []byte }

func (w *Writer) U8(v uint8)   { w.B = append(w.B, v) }
func (w *Writer) U32(v uint32) { w.B = binary.LittleEndian.AppendUint32(w.B, v) }
func (w *Writer) F32(v float32) {
	w.B = binary.LittleEndian.AppendUint32(w.B, math.Float32bits(v))
}
func (w *Writer) Str(s string) { w.U8(uint8(len(s))); w.B = append(w.B, s...) }

// F64s appends a one-dimensional float64 array.
func (w *Writer) F64s(v []float64) {
	w.U8(2)
	w.U8(1)
	w.B = binary.LittleEndian.AppendUint16(w.B, uint16(len(v)))
	for _, x := range v {
		w.B = binary.LittleEndian.AppendUint64(w.B, math.Float64bits(x))
	}
}

// Reader reads a payload; the first short read sets Err and every later read returns 0.
type Reader struct {
	B   []byte
	At  int
	Err error
}

func (r *Reader) take(n int) []byte {
	if r.Err != nil || r.At+n > len(r.B) {
		if r.Err == nil {
			r.Err = errors.New("payload ends too soon")
		}
		return make([]byte, n)
	}
	out := r.B[r.At : r.At+n]
	r.At += n
	return out
}

func (r *Reader) U8() uint8    { return r.take(1)[0] }
func (r *Reader) U16() uint16  { return binary.LittleEndian.Uint16(r.take(2)) }
func (r *Reader) U32() uint32  { return binary.LittleEndian.Uint32(r.take(4)) }
func (r *Reader) U64() uint64  { return binary.LittleEndian.Uint64(r.take(8)) }
func (r *Reader) F32() float32 { return math.Float32frombits(r.U32()) }
func (r *Reader) F64() float64 { return math.Float64frombits(r.U64()) }
func (r *Reader) Str() string  { return string(r.take(int(r.U8()))) }

// Array is a decoded array: its shape and its elements as float64.
type Array struct {
	Shape  []int
	Values []float64
}

// Array reads an array of any of the protocol's dtypes.
func (r *Reader) Array() Array {
	code, ndim := r.U8(), int(r.U8())
	a := Array{Shape: make([]int, ndim)}
	n := 1
	for k := range a.Shape {
		a.Shape[k] = int(r.U16())
		n *= a.Shape[k]
	}
	sizes := map[uint8]int{1: 4, 2: 8, 3: 1, 4: 2, 5: 4}
	size, ok := sizes[code]
	if !ok || ndim > 4 {
		r.Err = fmt.Errorf("unknown array dtype %d or %d dimensions", code, ndim)
		return a
	}
	raw := r.take(n * size)
	a.Values = make([]float64, n)
	for k := range a.Values {
		e := raw[k*size : (k+1)*size]
		switch code {
		case 1:
			a.Values[k] = float64(math.Float32frombits(binary.LittleEndian.Uint32(e)))
		case 2:
			a.Values[k] = math.Float64frombits(binary.LittleEndian.Uint64(e))
		case 3:
			a.Values[k] = float64(e[0])
		case 4:
			a.Values[k] = float64(int16(binary.LittleEndian.Uint16(e)))
		case 5:
			a.Values[k] = float64(int32(binary.LittleEndian.Uint32(e)))
		}
	}
	return a
}
