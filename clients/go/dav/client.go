package dav

import (
	"errors"
	"fmt"
	"net"
	"time"
)

// Device is one entry of the server's device list.
type Device struct {
	Name, Driver, Fields, CommandFields string
	Access                              uint8
	Rate                                float32
}

// Record is a device's data: its update count, the server's stamp (ns), the robot's clock
// (s) and the array.
type Record struct {
	Name   string
	Update uint32
	Stamp  uint64
	Time   float64
	Value  Array
}

// ServerError is the server's refusal of a request.
type ServerError struct {
	Code    uint16
	Message string
}

func (e *ServerError) Error() string { return fmt.Sprintf("server error %d: %s", e.Code, e.Message) }

// Client is a connection in PULL mode: data comes when asked for with ReadAll.
type Client struct {
	conn   *net.UDPConn
	secret []byte
	id     uint32
	seq    uint32
	Tries  int
	Wait   time.Duration
}

// Dial says HELLO to the server at addr ("host:port") in PULL mode.
func Dial(addr string, name string, secret []byte) (*Client, error) {
	raddr, err := net.ResolveUDPAddr("udp", addr)
	if err != nil {
		return nil, err
	}
	conn, err := net.DialUDP("udp", nil, raddr)
	if err != nil {
		return nil, err
	}
	c := &Client{conn: conn, secret: secret, Tries: 8, Wait: 250 * time.Millisecond}
	var w Writer
	w.Str(name)
	w.U8(ModePull)
	w.F32(0) // the server's period (unused in PULL mode)
	_, payload, err := c.Request(Hello, w.B, Welcome)
	if err != nil {
		conn.Close()
		return nil, err
	}
	r := Reader{B: payload}
	r.U32()
	c.id = r.U32()
	return c, r.Err
}

func (c *Client) send(kind uint8, payload []byte) (uint32, error) {
	c.seq++
	h := Header{Type: kind, Client: c.id, Seq: c.seq, Stamp: uint64(time.Now().UnixNano())}
	b, err := Pack(h, payload, c.secret)
	if err != nil {
		return 0, err
	}
	_, err = c.conn.Write(b)
	return c.seq, err
}

// Request sends until a reply of type want (or ERROR) names this request; returns it.
func (c *Client) Request(kind uint8, payload []byte, want uint8) (Header, []byte, error) {
	buf := make([]byte, 65536)
	for try := 0; try < c.Tries; try++ {
		seq, err := c.send(kind, payload)
		if err != nil {
			return Header{}, nil, err
		}
		deadline := time.Now().Add(c.Wait)
		for time.Now().Before(deadline) {
			c.conn.SetReadDeadline(deadline)
			n, err := c.conn.Read(buf)
			if err != nil {
				break
			}
			h, body, err := Unpack(buf[:n], c.secret)
			if err != nil {
				continue
			}
			if want == Data && h.Type == Data {
				return h, append([]byte(nil), body...), nil
			}
			if h.Type != want && h.Type != Error || len(body) < 4 {
				continue
			}
			r := Reader{B: body}
			if r.U32() != seq {
				continue
			}
			if h.Type == Error {
				code := r.U16()
				return h, nil, &ServerError{code, r.Str()}
			}
			return h, append([]byte(nil), body...), nil
		}
	}
	return Header{}, nil, errors.New("no answer from the server")
}

// Devices lists the server's devices.
func (c *Client) Devices() ([]Device, error) {
	_, payload, err := c.Request(List, nil, Devices)
	if err != nil {
		return nil, err
	}
	r := Reader{B: payload}
	r.U32()
	out := make([]Device, r.U16())
	for k := range out {
		d := &out[k]
		d.Name, d.Driver, d.Access, d.Rate = r.Str(), r.Str(), r.U8(), r.F32()
		d.Fields, d.CommandFields = r.Str(), r.Str()
	}
	return out, r.Err
}

// Open opens a device for AccessRead, AccessWrite or both.
func (c *Client) Open(name string, access uint8) error {
	var w Writer
	w.Str(name)
	w.U8(access)
	_, _, err := c.Request(Open, w.B, OK)
	return err
}

// Command sends a command to a device opened for write.
func (c *Client) Command(name string, values []float64) error {
	var w Writer
	w.Str(name)
	w.F64s(values)
	_, _, err := c.Request(Command, w.B, OK)
	return err
}

// ReadAll asks for the data of every device opened for read.
func (c *Client) ReadAll() (map[string]Record, error) {
	_, payload, err := c.Request(Read, nil, Data)
	if err != nil {
		return nil, err
	}
	r := Reader{B: payload}
	out := map[string]Record{}
	for n := int(r.U8()); n > 0; n-- {
		rec := Record{Name: r.Str(), Update: r.U32(), Stamp: r.U64(), Time: r.F64()}
		rec.Value = r.Array()
		out[rec.Name] = rec
	}
	return out, r.Err
}

// Close says BYE and closes the socket.
func (c *Client) Close() error {
	_, _, err := c.Request(Bye, nil, OK)
	c.conn.Close()
	return err
}
